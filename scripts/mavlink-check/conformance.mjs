// The independent side of pingpose's MAVLink conformance check (tests/mavlink/
// test_conformance.cpp), with node-mavlink only:
//  (a) parses the frames pingpose encoded (CPP_FRAMES) with MavLinkPacketSplitter and
//      MavLinkPacketParser, checks each frame's header, its signature with the key, every
//      field value against SPEC, and that node-mavlink serialises the same message to the
//      same bytes;
//  (b) serialises SPEC's node_frames (unsigned, signed, MAVLink 1) into NODE_FRAMES for
//      pingpose's parser;
//  (c) checks SPEC's enumeration constants against node-mavlink's enums.
// Prints one JSON object; exit 1 on any mismatch.
// Usage: node conformance.mjs SPEC.json CPP_FRAMES.bin NODE_FRAMES.bin
import { readFileSync, writeFileSync } from 'node:fs'
import {
  MavLinkPacketSplitter,
  MavLinkPacketParser,
  MavLinkProtocolV1,
  MavLinkProtocolV2,
  MavLinkPacketSignature,
  minimal,
  common,
} from 'node-mavlink'

const [specPath, cppFramesPath, nodeFramesPath] = process.argv.slice(2)
if (!nodeFramesPath) {
  console.error('usage: node conformance.mjs SPEC.json CPP_FRAMES.bin NODE_FRAMES.bin')
  process.exit(2)
}
const spec = JSON.parse(readFileSync(specPath, 'utf8'))
const key = Buffer.from(spec.key, 'hex')
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY }
const errors = []
const fail = (what) => {
  if (errors.length < 50) errors.push(what)
}

const is64 = (t) => t === 'int64_t' || t === 'uint64_t'

function classOf(message) {
  const clazz = REGISTRY[message.id]
  if (!clazz) throw new Error(`node-mavlink has no message ${message.id}`)
  if (clazz.MSG_NAME !== message.name) {
    fail(`message ${message.id}: node-mavlink calls it ${clazz.MSG_NAME}, pingpose ${message.name}`)
  }
  return clazz
}

// A SPEC value (64-bit integers as decimal strings) as node-mavlink holds it.
function toNode(field, value) {
  const type = field.type.replace('[]', '')
  if (field.type === 'char[]') return value
  if (field.type.endsWith('[]')) return value.map((v) => (is64(type) ? BigInt(v) : v))
  return is64(type) ? BigInt(value) : value
}

function sameScalar(type, got, want) {
  if (is64(type)) return got === BigInt(want)
  if (type === 'float') return got === Math.fround(want)
  return got === want
}

function checkFields(where, clazz, data, fields) {
  const known = new Set()
  for (const f of clazz.FIELDS) {
    known.add(f.source)
    const want = fields[f.source]
    const got = data[f.name]
    if (want === undefined) {
      fail(`${where}: field ${f.source} missing on pingpose's side`)
      continue
    }
    const type = f.type.replace('[]', '')
    let ok
    if (f.type === 'char[]') {
      ok = got === want
    } else if (f.type.endsWith('[]')) {
      ok = Array.isArray(want) && want.length === f.length && got.length === f.length &&
        got.every((g, i) => sameScalar(type, g, want[i]))
    } else {
      ok = sameScalar(type, got, want)
    }
    if (!ok) fail(`${where}: ${f.source} is ${String(got)}, expected ${JSON.stringify(want)}`)
  }
  for (const name of Object.keys(fields)) {
    if (!known.has(name)) fail(`${where}: pingpose has a field ${name} node-mavlink does not`)
  }
}

function serialize(message, frame) {
  const clazz = classOf(message)
  const m = new clazz()
  for (const f of clazz.FIELDS) m[f.name] = toNode(f, message.fields[f.source])
  if (frame.version === 1) {
    return new MavLinkProtocolV1(frame.system_id, frame.component_id).serialize(m, frame.seq)
  }
  if (!frame.signed) {
    return new MavLinkProtocolV2(frame.system_id, frame.component_id).serialize(m, frame.seq)
  }
  const unsigned = new MavLinkProtocolV2(
    frame.system_id, frame.component_id, MavLinkProtocolV2.IFLAG_SIGNED).serialize(m, frame.seq)
  const out = Buffer.concat([unsigned, Buffer.alloc(MavLinkPacketSignature.SIGNATURE_LENGTH)])
  const signature = new MavLinkPacketSignature(out)
  signature.linkId = frame.link_id
  signature.timestamp = Number(frame.timestamp)
  signature.signature = signature.calculate(key)
  return out
}

async function parse(bytes) {
  const splitter = new MavLinkPacketSplitter()
  const parser = splitter.pipe(new MavLinkPacketParser())
  const packets = []
  parser.on('data', (p) => packets.push(p))
  const done = new Promise((resolve) => parser.on('end', resolve))
  splitter.end(bytes)
  await done
  return { packets, invalid: splitter.invalidPackages, unknown: splitter.unknownPackagesCount }
}

// (a)
const { packets, invalid, unknown } = await parse(readFileSync(cppFramesPath))
if (invalid !== 0 || unknown !== 0) fail(`splitter: ${invalid} invalid, ${unknown} unknown packets`)
if (packets.length !== spec.cpp_frames.length) {
  fail(`read ${packets.length} frames, pingpose wrote ${spec.cpp_frames.length}`)
}
packets.forEach((packet, i) => {
  const frame = spec.cpp_frames[i]
  if (!frame) return
  const message = spec.messages[frame.message]
  const where = `pingpose frame ${i} (${message.name}${frame.signed ? ', signed' : ''})`
  const clazz = classOf(message)
  const h = packet.header
  if (packet.protocol.name !== 'MAV_V2') fail(`${where}: protocol ${packet.protocol.name}`)
  if (h.msgid !== message.id || h.seq !== frame.seq || h.sysid !== frame.system_id ||
      h.compid !== frame.component_id) {
    fail(`${where}: header ${JSON.stringify(h)}`)
  }
  if (h.incompatibilityFlags !== (frame.signed ? 1 : 0)) fail(`${where}: incompat flags`)
  if (frame.signed) {
    const s = packet.signature
    if (!s) {
      fail(`${where}: no signature`)
    } else {
      if (!s.matches(key)) fail(`${where}: signature does not match the key`)
      if (s.linkId !== frame.link_id) fail(`${where}: link id ${s.linkId}`)
      if (s.timestamp !== Number(frame.timestamp)) fail(`${where}: timestamp ${s.timestamp}`)
    }
  } else if (packet.signature) {
    fail(`${where}: unexpected signature`)
  }
  checkFields(where, clazz, packet.protocol.data(packet.payload, clazz), message.fields)
  const mine = serialize(message, frame)
  if (!mine.equals(packet.buffer)) {
    fail(`${where}: node-mavlink serialises ${mine.toString('hex')}, pingpose ${packet.buffer.toString('hex')}`)
  }
})

// (b)
const out = Buffer.concat(spec.node_frames.map((f) => serialize(spec.messages[f.message], f)))
writeFileSync(nodeFramesPath, out)

// (c)
let constants = 0
for (const c of spec.constants) {
  const enumName = c.enum.split('_').map((w) => w[0] + w.slice(1).toLowerCase()).join('')
  const e = common[enumName] ?? minimal[enumName]
  if (!e) {
    fail(`constant ${c.enum}: no enum ${enumName} in node-mavlink`)
  } else if (e[c.entry] !== c.value) {
    fail(`constant ${c.enum}_${c.entry}: node-mavlink ${e[c.entry]}, pingpose ${c.value}`)
  } else {
    ++constants
  }
}

console.log(JSON.stringify({
  cpp_frames_checked: packets.length,
  node_frames_written: spec.node_frames.length,
  node_bytes: out.length,
  constants_checked: constants,
  errors,
}))
process.exit(errors.length === 0 ? 0 : 1)
