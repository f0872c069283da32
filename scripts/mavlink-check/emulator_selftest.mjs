#!/usr/bin/env node
// Self-test of emulator.mjs: a node-mavlink client (standing in for the agent) drives seven
// emulators, six sequences in parallel, over UDP on 127.0.0.1: the PX4 offboard sequence, the
// ArduCopter GUIDED_NOGPS sequence, MAVLink 2 signing, PX4 landing and auto-disarm, PX4
// position offboard, and parameters / climb-rate thrust / pilot fallbacks; it checks what
// comes back on the link and on the emulators' stdout. Prints one line per check and a closing
// "N passed, N failed" line; exit 1 if any check failed. Takes about 20 s.
// Usage: bash scripts/mavlink-check/install.sh && node scripts/mavlink-check/emulator_selftest.mjs
import { spawn } from "node:child_process";
import dgram from "node:dgram";
import readline from "node:readline";
import { fileURLToPath } from "node:url";
import { randomBytes } from "node:crypto";
import {
  MavLinkPacketSplitter,
  MavLinkPacketParser,
  MavLinkProtocolV2,
  MavLinkPacketSignature,
  minimal,
  common,
  standard,
} from "node-mavlink";

const EMULATOR = fileURLToPath(new URL("./emulator.mjs", import.meta.url));
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...standard.REGISTRY };
const T0 = Date.now();
const now = () => (Date.now() - T0) / 1000;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
// Seven Node processes start at once: let each emulator settle after its first HEARTBEAT
// before the steps whose timing it judges (its 0.5 s and 1 s rules run on wall-clock time).
const SETTLE_MS = 1000;
const MSG = { HEARTBEAT: 0, SYS_STATUS: 1, PARAM_VALUE: 22, ATTITUDE: 30, ATTITUDE_QUATERNION: 31, LOCAL_POSITION_NED: 32, COMMAND_ACK: 77, HIGHRES_IMU: 105, TIMESYNC: 111, EXTENDED_SYS_STATE: 245, STATUSTEXT: 253 };
const CMD = common.MavCmd;
const PX4_MODE = (main, sub = 0) => ((main << 16) | (sub << 24)) >>> 0;

let passed = 0;
let failed = 0;
const failures = [];
function check(scope, cond, label, detail = "") {
  if (cond) {
    passed++;
    console.log(`ok   [${scope}] ${label}`);
  } else {
    failed++;
    failures.push(`[${scope}] ${label}${detail ? `: ${detail}` : ""}`);
    console.log(`FAIL [${scope}] ${label}${detail ? `: ${detail}` : ""}`);
  }
  return cond;
}

// ---------------------------------------------------------------- the emulator process
class Emulator {
  constructor(name, args) {
    this.name = name;
    this.events = [];
    this.waiters = [];
    this.proc = spawn(process.execPath, [EMULATOR, ...args], { stdio: ["pipe", "pipe", "pipe"] });
    this.stderr = "";
    this.proc.stderr.on("data", (d) => (this.stderr += d));
    this.exited = new Promise((r) => this.proc.on("exit", (code) => r(code)));
    readline.createInterface({ input: this.proc.stdout }).on("line", (line) => {
      let e;
      try {
        e = JSON.parse(line);
      } catch {
        e = { event: "NOT_JSON", line };
      }
      this.events.push(e);
      for (const w of [...this.waiters]) if (w.pred(e)) w.resolve(e);
    });
  }
  control(obj) {
    this.proc.stdin.write(JSON.stringify(obj) + "\n");
  }
  mark() {
    return this.events.length;
  }
  // The first event from index `from` (default: from now on) that matches.
  waitEvent(pred, timeoutMs, what, from = this.events.length) {
    const hit = this.events.slice(from).find(pred);
    if (hit) return Promise.resolve(hit);
    return new Promise((resolve, reject) => {
      const w = {
        pred,
        resolve: (e) => {
          clearTimeout(w.timer);
          this.waiters.splice(this.waiters.indexOf(w), 1);
          resolve(e);
        },
      };
      w.timer = setTimeout(() => {
        this.waiters.splice(this.waiters.indexOf(w), 1);
        reject(new Error(`no emulator event ${what} within ${timeoutMs} ms${this.stderr ? `; stderr: ${this.stderr.trim()}` : ""}`));
      }, timeoutMs);
      this.waiters.push(w);
    });
  }
  async stop() {
    this.control({ cmd: "quit" });
    const t = setTimeout(() => this.proc.kill("SIGKILL"), 2000);
    const code = await this.exited;
    clearTimeout(t);
    return code;
  }
}

// ---------------------------------------------------------------- the client ("agent") link
class Link {
  constructor(name, { key = null, sysid = 245, compid = 191 } = {}) {
    this.name = name;
    this.key = key;
    this.proto = new MavLinkProtocolV2(sysid, compid, 0);
    this.signedProto = new MavLinkProtocolV2(sysid, compid, MavLinkProtocolV2.IFLAG_SIGNED);
    this.seq = 0;
    this.signTs = 0;
    this.sock = dgram.createSocket("udp4");
    this.waiters = [];
    this.last = {};
    this.counts = {};
    this.handlers = {};
    this.rxCount = 0;
    this.lastRxT = 0;
    this.gaps = [];
    this.unsigned = 0;
    this.badSignature = 0;
    this.nonIncreasingTs = 0;
    this.lastRxSignTs = 0;
    this.remote = null;
  }
  async bind() {
    await new Promise((r) => this.sock.bind(0, "127.0.0.1", r));
    try {
      this.sock.setRecvBufferSize(2 * 1024 * 1024); // datagrams wait there while we wait for a CPU
    } catch {
      /* keep the default */
    }
    this.sock.on("message", (buf) => {
      const splitter = new MavLinkPacketSplitter();
      const parser = new MavLinkPacketParser();
      splitter.pipe(parser);
      parser.on("data", (pk) => this.onPacket(pk));
      splitter.end(buf);
    });
    return this.sock.address().port;
  }
  onPacket(pk) {
    const t = now();
    if (this.rxCount > 0) this.gaps.push({ t, gap: t - this.lastRxT });
    this.rxCount++;
    this.lastRxT = t;
    if (this.key) {
      if (!pk.signature) this.unsigned++;
      else if (!pk.signature.matches(this.key)) this.badSignature++;
      else {
        if (pk.signature.timestamp <= this.lastRxSignTs) this.nonIncreasingTs++;
        this.lastRxSignTs = pk.signature.timestamp;
      }
    }
    const id = pk.header.msgid;
    const clazz = REGISTRY[id];
    if (!clazz) return;
    const e = { id, m: pk.protocol.data(pk.payload, clazz), t, hdr: pk.header };
    this.last[id] = e;
    this.counts[id] = (this.counts[id] ?? 0) + 1;
    for (const h of this.handlers[id] ?? []) h(e);
    for (const w of [...this.waiters]) if (w.id === id && w.pred(e.m, e)) w.resolve(e);
  }
  waitMsg(id, pred = () => true, timeoutMs = 2000, what = `msg ${id}`) {
    return new Promise((resolve, reject) => {
      const w = {
        id,
        pred,
        resolve: (e) => {
          clearTimeout(w.timer);
          this.waiters.splice(this.waiters.indexOf(w), 1);
          resolve(e);
        },
      };
      w.timer = setTimeout(() => {
        this.waiters.splice(this.waiters.indexOf(w), 1);
        reject(new Error(`no ${what} within ${timeoutMs} ms`));
      }, timeoutMs);
      this.waiters.push(w);
    });
  }
  // Serialized (and signed, with this link's key or `key`) frame of msg.
  frame(msg, key = this.key) {
    let buf = (key ? this.signedProto : this.proto).serialize(msg, this.seq);
    this.seq = (this.seq + 1) & 255;
    if (key) {
      buf = this.signedProto.sign(buf, 0, key);
      const sig = new MavLinkPacketSignature(buf);
      const ts = Math.floor((Date.now() - MavLinkProtocolV2.SIGNATURE_START_TIME) * 100);
      this.signTs = Math.max(ts, this.signTs + 1);
      sig.timestamp = this.signTs;
      sig.signature = sig.calculate(key);
    }
    return buf;
  }
  sendRaw(buf) {
    this.sock.send(buf, this.remote.port, this.remote.host);
  }
  send(msg) {
    this.sendRaw(this.frame(msg));
  }
  async command(command, params = [], timeoutMs = 3000) {
    const m = new common.CommandLong();
    const p = [...params, 0, 0, 0, 0, 0, 0, 0].slice(0, 7);
    Object.assign(m, { targetSystem: 1, targetComponent: 1, command, confirmation: 0, _param1: p[0], _param2: p[1], _param3: p[2], _param4: p[3], _param5: p[4], _param6: p[5], _param7: p[6] });
    const ack = this.waitMsg(MSG.COMMAND_ACK, (a) => a.command === command, timeoutMs, `COMMAND_ACK for command ${command}`);
    this.send(m);
    return (await ack).m.result;
  }
  heartbeats() {
    const beat = () => {
      const h = new minimal.Heartbeat();
      Object.assign(h, { type: minimal.MavType.ONBOARD_CONTROLLER, autopilot: minimal.MavAutopilot.INVALID, baseMode: 0, customMode: 0, systemStatus: minimal.MavState.ACTIVE, mavlinkVersion: 3 });
      this.send(h);
    };
    beat();
    this.hbTimer = setInterval(beat, 1000);
  }
  // SET_ATTITUDE_TARGET at 50 Hz from the fields of the returned object while `on`.
  attitudeStream() {
    const s = { q: [1, 0, 0, 0], thrust: 0, typeMask: 7, yawRate: 0, on: false, holdZ: null };
    // holdZ: thrust from a PD loop on LOCAL_POSITION_NED z (NED), as an agent's height loop.
    this.onMsg(MSG.LOCAL_POSITION_NED, (e) => {
      if (s.holdZ !== null) s.thrust = Math.min(0.8, Math.max(0.2, 0.5 + 0.12 * (e.m.z - s.holdZ) + 0.12 * e.m.vz));
    });
    s.timer = setInterval(() => {
      if (!s.on) return;
      const m = new common.SetAttitudeTarget();
      Object.assign(m, { timeBootMs: Math.floor(now() * 1000), q: s.q, bodyRollRate: 0, bodyPitchRate: 0, bodyYawRate: s.yawRate, thrust: s.thrust, targetSystem: 1, targetComponent: 1, typeMask: s.typeMask, thrustBody: [] });
      this.send(m);
    }, 20);
    return s;
  }
  positionStream() {
    const s = { pos: [0, 0, -1], yaw: 0, on: false };
    s.timer = setInterval(() => {
      if (!s.on) return;
      const m = new common.SetPositionTargetLocalNed();
      Object.assign(m, { timeBootMs: Math.floor(now() * 1000), x: s.pos[0], y: s.pos[1], z: s.pos[2], vx: 0, vy: 0, vz: 0, afx: 0, afy: 0, afz: 0, yaw: s.yaw, yawRate: 0, typeMask: 0b100111111000 /* velocity, acceleration, yaw rate ignored */, targetSystem: 1, targetComponent: 1, coordinateFrame: common.MavFrame.LOCAL_NED });
      this.send(m);
    }, 20);
    return s;
  }
  // Echo LOCAL_POSITION_NED back as VISION_POSITION_ESTIMATE while `on`: a perfect camera pose.
  visionEcho({ odometry = false } = {}) {
    const s = { on: false };
    this.onMsg(MSG.LOCAL_POSITION_NED, (e) => {
      if (!s.on) return;
      if (odometry) {
        const q = this.last[MSG.ATTITUDE_QUATERNION]?.m ?? { q1: 1, q2: 0, q3: 0, q4: 0 };
        const o = new common.Odometry();
        Object.assign(o, { timeUsec: BigInt(Date.now()) * 1000n, x: e.m.x, y: e.m.y, z: e.m.z, q: [q.q1, q.q2, q.q3, q.q4], vx: NaN, vy: NaN, vz: NaN, rollspeed: NaN, pitchspeed: NaN, yawspeed: NaN, poseCovariance: [NaN], velocityCovariance: [NaN], frameId: common.MavFrame.LOCAL_NED, childFrameId: common.MavFrame.BODY_FRD, resetCounter: 0, estimatorType: common.MavEstimatorType.VISION, quality: 100 });
        this.send(o);
        return;
      }
      const a = this.last[MSG.ATTITUDE]?.m ?? { roll: 0, pitch: 0, yaw: 0 };
      const v = new common.VisionPositionEstimate();
      Object.assign(v, { usec: BigInt(Date.now()) * 1000n, x: e.m.x, y: e.m.y, z: e.m.z, roll: a.roll, pitch: a.pitch, yaw: a.yaw, covariance: [], resetCounter: 0 });
      this.send(v);
    });
    return s;
  }
  onMsg(id, fn) {
    (this.handlers[id] ??= []).push(fn);
  }
  close() {
    clearInterval(this.hbTimer);
    this.sock.close();
  }
}

// The emulator's last `refused` event, for the detail of a failed check.
const why = (emu) => JSON.stringify([...emu.events].reverse().find((e) => e.event === "refused") ?? null);
const hb = (link, pred, timeoutMs, what) => link.waitMsg(MSG.HEARTBEAT, pred, timeoutMs, `HEARTBEAT ${what}`);
const statusText = (link, pred, timeoutMs, what) => link.waitMsg(MSG.STATUSTEXT, pred, timeoutMs, `STATUSTEXT ${what}`);
const qRoll = (r) => [Math.cos(r / 2), Math.sin(r / 2), 0, 0];

// ---------------------------------------------------------------- PX4
async function px4() {
  const S = "px4";
  const link = new Link(S);
  const port = await link.bind();
  // --agent: the emulator sends to us from the start, as PX4 SITL sends to 14540.
  const emu = new Emulator(S, ["--autopilot", "px4", "--listen", "127.0.0.1:0", "--agent", `127.0.0.1:${port}`, "--seed", "7"]);
  const att = link.attitudeStream();
  const pos = link.positionStream();
  const vision = link.visionEcho();
  try {
    const ready = await emu.waitEvent((e) => e.event === "ready", 15000, "ready", 0);
    check(S, emu.events[0].event === "ready" && Number.isInteger(ready.port) && ready.port > 0, "first stdout line is ready with the port", JSON.stringify(emu.events[0]));
    link.remote = { host: "127.0.0.1", port: ready.port };
    link.heartbeats();

    const h = await hb(link, () => true, 5000, "first");
    check(S, h.m.autopilot === 12 && h.m.type === 2, "HEARTBEAT: autopilot PX4 (12), type QUADROTOR", `autopilot ${h.m.autopilot} type ${h.m.type}`);
    check(S, h.m.customMode === PX4_MODE(1) && (h.m.baseMode & 1) && !(h.m.baseMode & 128) && h.m.systemStatus === 3, "HEARTBEAT: MANUAL, custom mode enabled, disarmed, STANDBY", `custom ${h.m.customMode} base ${h.m.baseMode} status ${h.m.systemStatus}`);
    check(S, h.hdr.sysid === 1 && h.hdr.compid === 1 && h.hdr.magic === 0xfd, "HEARTBEAT: MAVLink 2 from 1/1");

    // Rates over ~1.5 s of the emulator's clock (ATTITUDE's time_boot_ms, so that a loaded
    // machine delaying the datagrams does not count), with a tolerance of one message more
    // or less at either end.
    await link.waitMsg(MSG.ATTITUDE, () => true, 3000, "ATTITUDE");
    const c0 = { ...link.counts };
    const b0 = link.last[MSG.ATTITUDE].m.timeBootMs;
    await sleep(1500);
    const c1 = { ...link.counts };
    const window = (link.last[MSG.ATTITUDE].m.timeBootMs - b0) / 1000;
    const rate = (id) => ((c1[id] ?? 0) - (c0[id] ?? 0)) / window;
    // Not more than the rate, and at least 60 % of it: an emulator starved of CPU sends fewer
    // (as an autopilot would); the ratios between streams do not depend on that.
    const about = (id, hz) => rate(id) <= 1.1 * hz + 1.5 / window && rate(id) >= 0.6 * hz - 1.5 / window;
    for (const [name, hz] of [["ATTITUDE", 50], ["ATTITUDE_QUATERNION", 50], ["HIGHRES_IMU", 50], ["LOCAL_POSITION_NED", 30], ["EXTENDED_SYS_STATE", 5]]) {
      check(S, about(MSG[name], hz), `${name} ~${hz} Hz`, `${rate(MSG[name]).toFixed(1)}/s over ${window.toFixed(2)} s`);
    }
    const ratio = (a, b) => rate(MSG[a]) / rate(MSG[b]);
    check(S, ratio("ATTITUDE", "LOCAL_POSITION_NED") > 1.3 && ratio("ATTITUDE", "LOCAL_POSITION_NED") < 2.1, "ATTITUDE : LOCAL_POSITION_NED ~ 50 : 30", ratio("ATTITUDE", "LOCAL_POSITION_NED").toFixed(2));
    check(S, ratio("ATTITUDE", "EXTENDED_SYS_STATE") > 7 && ratio("ATTITUDE", "EXTENDED_SYS_STATE") < 14, "ATTITUDE : EXTENDED_SYS_STATE ~ 50 : 5", ratio("ATTITUDE", "EXTENDED_SYS_STATE").toFixed(2));
    const imu = link.last[MSG.HIGHRES_IMU].m;
    check(S, Math.abs(imu.zacc + 9.81) < 0.3 && Math.abs(imu.xacc) < 0.3 && Math.abs(imu.yacc) < 0.3, "HIGHRES_IMU at rest, level: acc = (0, 0, -9.81) in FRD", `(${imu.xacc.toFixed(2)}, ${imu.yacc.toFixed(2)}, ${imu.zacc.toFixed(2)})`);
    check(S, link.last[MSG.SYS_STATUS]?.m.voltageBattery > 10000, "SYS_STATUS battery voltage", `${link.last[MSG.SYS_STATUS]?.m.voltageBattery} mV`);
    check(S, link.last[MSG.EXTENDED_SYS_STATE]?.m.landedState === 1, "EXTENDED_SYS_STATE ON_GROUND");

    // TIMESYNC request -> reply.
    const ts = new common.TimeSync();
    Object.assign(ts, { tc1: 0n, ts1: 123456789n, targetSystem: 1, targetComponent: 1 });
    const tsReply = link.waitMsg(MSG.TIMESYNC, (m) => m.ts1 === 123456789n, 3000, "TIMESYNC reply");
    link.send(ts);
    const tr = (await tsReply).m;
    check(S, tr.tc1 > 0n && tr.tc1 < 3600n * 1000000000n, "TIMESYNC reply: tc1 = emulator time in ns, ts1 echoed", `tc1 ${tr.tc1}`);

    check(S, (await link.command(31010)) === 3, "unknown command -> UNSUPPORTED");
    check(S, (await link.command(CMD.SET_MESSAGE_INTERVAL, [31, 20000])) === 0, "SET_MESSAGE_INTERVAL -> ACCEPTED");

    // OFFBOARD without a set-point stream.
    let st = statusText(link, (m) => /offboard/i.test(m.text), 3000, "about offboard");
    let r = await link.command(CMD.DO_SET_MODE, [1, 6, 0]);
    check(S, r === 1 || r === 2, "OFFBOARD without set-points refused (TEMPORARILY_REJECTED/DENIED)", `result ${r}`);
    check(S, !!(await st), "  ... with a STATUSTEXT", (await st).m.text);

    // refuse_arm.
    const reason = "Preflight Fail: Accel uncalibrated";
    emu.control({ cmd: "refuse_arm", reason });
    await emu.waitEvent((e) => e.event === "control" && e.cmd === "refuse_arm", 3000, "control refuse_arm", 0);
    st = statusText(link, (m) => m.text === reason, 3000, "with the refusal reason");
    r = await link.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 2, "refuse_arm: arm -> DENIED", `result ${r}`);
    const stm = (await st).m;
    check(S, stm.severity === 2, "  ... STATUSTEXT CRITICAL with the reason", `severity ${stm.severity} '${stm.text}'`);
    r = await link.command(CMD.COMPONENT_ARM_DISARM, [1, 21196]);
    check(S, r === 2, "refuse_arm: arm with param2 21196 still DENIED (external command)", `result ${r}`);
    emu.control({ cmd: "allow_arm" });
    // stdin and UDP are separate channels: wait for the emulator's echo before arming.
    await emu.waitEvent((e) => e.event === "control" && e.cmd === "allow_arm", 3000, "control allow_arm", 0);

    // Set-point stream: 0.6 s is not enough, 1.5 s is.
    vision.on = true;
    att.thrust = 0;
    att.on = true;
    await sleep(600);
    r = await link.command(CMD.DO_SET_MODE, [1, 6, 0]);
    check(S, r !== 0, "OFFBOARD after 0.6 s of set-points still refused", `result ${r}`);
    await sleep(900);
    r = await link.command(CMD.DO_SET_MODE, [1, 6, 0]);
    check(S, r === 0, "OFFBOARD after 1.5 s of 50 Hz set-points ACCEPTED", `result ${r} ${why(emu)}`);
    const hOff = await hb(link, (m) => m.customMode === PX4_MODE(6), 3000, "OFFBOARD");
    check(S, (hOff.m.baseMode & 1) !== 0, "HEARTBEAT shows OFFBOARD (6 << 16)");
    await emu.waitEvent((e) => e.event === "position_estimate" && e.valid, 3000, "position_estimate valid", 0);

    // Arm and climb.
    r = await link.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 0, "arm in OFFBOARD ACCEPTED", `result ${r} ${why(emu)}`);
    const hArm = await hb(link, (m) => (m.baseMode & 128) !== 0, 3000, "armed");
    check(S, hArm.m.systemStatus === 4, "HEARTBEAT armed, ACTIVE");
    att.thrust = 0.65;
    const up = await link.waitMsg(MSG.LOCAL_POSITION_NED, (m) => m.z < -0.5, 3000, "LOCAL_POSITION_NED z < -0.5 with thrust 0.65");
    check(S, up.m.vz < 0, "climbs with thrust > hover (z < -0.5 m, vz < 0)", `z ${up.m.z.toFixed(2)} vz ${up.m.vz.toFixed(2)}`);
    await link.waitMsg(MSG.EXTENDED_SYS_STATE, (m) => m.landedState === 2, 3000, "EXTENDED_SYS_STATE IN_AIR");
    check(S, true, "EXTENDED_SYS_STATE IN_AIR");
    att.thrust = 0.5;
    // Attitude follows q (NED/FRD): roll 0.15 rad.
    att.q = qRoll(0.15);
    await sleep(450);
    const roll = link.last[MSG.ATTITUDE].m.roll;
    check(S, Math.abs(roll - 0.15) < 0.02, "attitude follows SET_ATTITUDE_TARGET q (roll 0.15 rad)", `roll ${roll.toFixed(3)}`);
    att.q = [1, 0, 0, 0];
    // PX4: body_yaw_rate is feed-forward; the yaw target stays q's (0): no turning.
    att.typeMask = 3;
    att.yawRate = 0.5;
    await sleep(600);
    const yaw = link.last[MSG.ATTITUDE].m.yaw;
    check(S, Math.abs(yaw) < 0.1, "body_yaw_rate with q's yaw fixed at 0: yaw stays near 0 (feed-forward only)", `yaw ${yaw.toFixed(3)}`);
    att.typeMask = 7;
    att.yawRate = 0;
    await sleep(300);

    r = await link.command(CMD.COMPONENT_ARM_DISARM, [0]);
    check(S, r === 2, "normal disarm in the air DENIED", `result ${r}`);

    // Stop the stream: COM_OF_LOSS_T -> Position (vision gives a position estimate).
    const mark = emu.mark();
    att.on = false;
    const tStop = now();
    const hPos = await hb(link, (m) => m.customMode === PX4_MODE(3), 3000, "POSCTL after set-point loss");
    const lost = await emu.waitEvent((e) => e.event === "setpoint_stream_lost", 3000, "setpoint_stream_lost", mark);
    const dt = lost.silent_s;
    check(S, dt >= 1.0 && dt < 1.3, "set-point loss detected after COM_OF_LOSS_T (1 s)", `${dt} s`);
    check(S, hPos.t - tStop < 2.5 && lost.action === "failsafe:POSCTL", "left OFFBOARD for Position (position estimate valid)", JSON.stringify(lost));
    check(S, emu.events.slice(mark).some((e) => e.event === "statustext" && /failsafe/i.test(e.text)), "  ... with a failsafe STATUSTEXT");

    // Back to OFFBOARD, then the pilot flips to ALTCTL.
    att.on = true;
    await sleep(1500);
    r = await link.command(CMD.DO_SET_MODE, [1, 6, 0]);
    check(S, r === 0, "OFFBOARD again after 1.5 s of set-points", `result ${r} ${why(emu)}`);
    await hb(link, (m) => m.customMode === PX4_MODE(6), 3000, "OFFBOARD again");
    emu.control({ cmd: "pilot_mode", mode: "ALTCTL" });
    await hb(link, (m) => m.customMode === PX4_MODE(2), 3000, "ALTCTL after pilot_mode");
    const ev = await emu.waitEvent((e) => e.event === "mode" && e.mode === "ALTCTL", 3000, "mode ALTCTL", 0);
    check(S, ev.reason === "pilot" && ev.previous === "OFFBOARD", "pilot_mode ALTCTL: HEARTBEAT shows ALTCTL (2 << 16), left OFFBOARD");

    // mute_heartbeat: no datagrams at all for that long.
    const g0 = link.gaps.length;
    emu.control({ cmd: "mute_heartbeat", seconds: 1.5 });
    await emu.waitEvent((e) => e.event === "link_unmuted", 3000, "link_unmuted");
    await hb(link, () => true, 3000, "after mute");
    const maxGap = Math.max(...link.gaps.slice(g0).map((g) => g.gap));
    check(S, maxGap > 1.3 && maxGap < 2.2, "mute_heartbeat 1.5: all output stops ~1.5 s, then resumes", `longest gap ${maxGap.toFixed(2)} s`);

    // Forced disarm in the air.
    r = await link.command(CMD.COMPONENT_ARM_DISARM, [0, 21196]);
    check(S, r === 0, "forced disarm (21196) in the air ACCEPTED", `result ${r}`);
    await hb(link, (m) => (m.baseMode & 128) === 0, 3000, "disarmed");
    check(S, true, "HEARTBEAT disarmed");
    att.on = false;

    // Position set-points without a position estimate: OFFBOARD refused.
    vision.on = false;
    await emu.waitEvent((e) => e.event === "position_estimate" && !e.valid, 3000, "position_estimate invalid");
    pos.on = true;
    await sleep(1500);
    st = statusText(link, (m) => /position/i.test(m.text), 3000, "about position");
    r = await link.command(CMD.DO_SET_MODE, [1, 6, 0]);
    check(S, r === 1 || r === 2, "OFFBOARD with position set-points but no position estimate refused", `result ${r}`);
    check(S, !!(await st), "  ... with a STATUSTEXT", (await st).m.text);
    pos.on = false;
  } catch (e) {
    check(S, false, "sequence aborted", e.message);
  } finally {
    clearInterval(att.timer);
    clearInterval(pos.timer);
    const code = await emu.stop();
    check(S, code === 0, "emulator quits with 0 on {\"cmd\":\"quit\"}", `exit ${code}`);
    link.close();
  }
}

// ---------------------------------------------------------------- ArduPilot
async function ardupilot() {
  const S = "ardupilot";
  const link = new Link(S);
  await link.bind();
  // No --agent: it answers the address of the last datagram it received.
  const emu = new Emulator(S, ["--autopilot", "ardupilot", "--listen", "127.0.0.1:0", "--seed", "3"]);
  const att = link.attitudeStream();
  try {
    const ready = await emu.waitEvent((e) => e.event === "ready", 15000, "ready", 0);
    link.remote = { host: "127.0.0.1", port: ready.port };
    await sleep(300);
    check(S, link.rxCount === 0, "sends nothing before a datagram arrives (no --agent)", `${link.rxCount} received`);
    link.heartbeats();
    const h = await hb(link, () => true, 5000, "first");
    check(S, h.m.autopilot === 3 && h.m.type === 2 && h.m.customMode === 0 && !(h.m.baseMode & 128), "HEARTBEAT: ARDUPILOTMEGA (3), QUADROTOR, STABILIZE (0), disarmed", `autopilot ${h.m.autopilot} custom ${h.m.customMode} base ${h.m.baseMode}`);
    await emu.waitEvent((e) => e.event === "peer_heartbeat", 3000, "peer_heartbeat", 0);

    // PARAM: GUID_OPTIONS is 8 (thrust as thrust), C-cast encoding.
    const pr = new common.ParamRequestRead();
    Object.assign(pr, { targetSystem: 1, targetComponent: 1, paramId: "GUID_OPTIONS", paramIndex: -1 });
    const pv = link.waitMsg(MSG.PARAM_VALUE, (m) => m.paramId === "GUID_OPTIONS", 3000, "PARAM_VALUE GUID_OPTIONS");
    link.send(pr);
    check(S, (await pv).m.paramValue === 8, "PARAM_VALUE GUID_OPTIONS = 8 (bit 3: thrust is thrust)", `${(await pv).m.paramValue}`);

    // SET_MODE GUIDED_NOGPS: acked with command = 11 (the SET_MODE message id).
    const sm = new common.SetMode();
    Object.assign(sm, { targetSystem: 1, baseMode: 1, customMode: 20 });
    const smAck = link.waitMsg(MSG.COMMAND_ACK, (m) => m.command === 11, 3000, "COMMAND_ACK for SET_MODE");
    link.send(sm);
    check(S, (await smAck).m.result === 0, "SET_MODE GUIDED_NOGPS -> COMMAND_ACK(11) ACCEPTED");
    await hb(link, (m) => m.customMode === 20, 3000, "GUIDED_NOGPS");
    check(S, true, "HEARTBEAT shows GUIDED_NOGPS (20)");

    // GUIDED needs a position estimate.
    let st = statusText(link, (m) => /requires position/.test(m.text), 3000, "requires position");
    let r = await link.command(CMD.DO_SET_MODE, [1, 4]);
    check(S, r === 4, "GUIDED without a position estimate -> FAILED", `result ${r}`);
    check(S, !!(await st), "  ... with a STATUSTEXT", (await st).m.text);

    // refuse_arm.
    const reason = "PreArm: Gyros inconsistent";
    emu.control({ cmd: "refuse_arm", reason });
    await emu.waitEvent((e) => e.event === "control" && e.cmd === "refuse_arm", 3000, "control refuse_arm", 0);
    st = statusText(link, (m) => m.text === reason, 3000, "with the refusal reason");
    r = await link.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 4, "refuse_arm: arm -> FAILED (ArduPilot's result)", `result ${r}`);
    check(S, (await st).m.severity === 2, "  ... STATUSTEXT CRITICAL with the reason");
    emu.control({ cmd: "allow_arm" });
    // stdin and UDP are separate channels: wait for the emulator's echo before arming.
    await emu.waitEvent((e) => e.event === "control" && e.cmd === "allow_arm", 3000, "control allow_arm", 0);

    r = await link.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 0, "arm in GUIDED_NOGPS ACCEPTED", `result ${r}`);
    await hb(link, (m) => (m.baseMode & 128) !== 0 && m.systemStatus === 4, 3000, "armed");

    // Climb with thrust > hover (thrust interpreted as thrust).
    att.thrust = 0.65;
    att.on = true;
    const upM = await link.waitMsg(MSG.LOCAL_POSITION_NED, (m) => m.z < -0.5, 3000, "z < -0.5 with thrust 0.65");
    check(S, upM.m.vz < 0, "climbs with thrust 0.65 > MOT_THST_HOVER 0.5", `z ${upM.m.z.toFixed(2)}`);
    att.thrust = 0.5;
    att.q = qRoll(-0.15);
    await sleep(450);
    const roll = link.last[MSG.ATTITUDE].m.roll;
    check(S, Math.abs(roll + 0.15) < 0.02, "attitude follows q (roll -0.15 rad)", `roll ${roll.toFixed(3)}`);
    att.q = [1, 0, 0, 0];
    await sleep(300);

    r = await link.command(CMD.COMPONENT_ARM_DISARM, [0]);
    check(S, r === 4, "normal disarm in the air -> FAILED", `result ${r}`);

    // GUID_TIMEOUT: the last set-point (tilted, climbing) holds until 3 s, then level, zero climb.
    att.q = qRoll(0.1);
    att.thrust = 0.56;
    await sleep(300);
    const mark = emu.mark();
    att.on = false;
    await sleep(2000);
    const mid = { ...link.last[MSG.LOCAL_POSITION_NED].m, roll: link.last[MSG.ATTITUDE].m.roll };
    check(S, mid.vz < -0.1 && Math.abs(mid.roll - 0.1) < 0.03, "2 s after the last set-point it still flies it (before GUID_TIMEOUT)", `vz ${mid.vz.toFixed(2)} roll ${mid.roll.toFixed(3)}`);
    const lost = await emu.waitEvent((e) => e.event === "setpoint_stream_lost", 3000, "setpoint_stream_lost", mark);
    check(S, lost.silent_s >= 3.0 && lost.silent_s < 3.3 && lost.action === "level_zero_climb", "GUID_TIMEOUT 3 s: level, zero climb", JSON.stringify(lost));
    await sleep(1500);
    const after = { ...link.last[MSG.LOCAL_POSITION_NED].m, roll: link.last[MSG.ATTITUDE].m.roll };
    check(S, Math.abs(after.vz) < 0.25 && Math.abs(after.roll) < 0.02, "  ... 1.5 s later: level and not climbing", `vz ${after.vz.toFixed(2)} roll ${after.roll.toFixed(3)}`);
    check(S, link.last[MSG.HEARTBEAT].m.customMode === 20, "  ... still in GUIDED_NOGPS");

    // Pilot switches to ALT_HOLD; set-points are then ignored.
    emu.control({ cmd: "pilot_mode", mode: "ALT_HOLD" });
    await hb(link, (m) => m.customMode === 2, 3000, "ALT_HOLD after pilot_mode");
    check(S, true, "pilot_mode ALT_HOLD: HEARTBEAT shows ALT_HOLD (2), left GUIDED_NOGPS");
    const m2 = emu.mark();
    att.on = true;
    await emu.waitEvent((e) => e.event === "ignored" && e.msg === "SET_ATTITUDE_TARGET", 3000, "ignored SET_ATTITUDE_TARGET", m2);
    check(S, true, "SET_ATTITUDE_TARGET outside GUIDED/GUIDED_NOGPS is ignored");
    att.on = false;

    // NAV_LAND -> LAND, LANDING.
    r = await link.command(CMD.NAV_LAND);
    check(S, r === 0, "NAV_LAND ACCEPTED", `result ${r}`);
    await hb(link, (m) => m.customMode === 9, 3000, "LAND");
    await link.waitMsg(MSG.EXTENDED_SYS_STATE, (m) => m.landedState === 4, 3000, "EXTENDED_SYS_STATE LANDING");
    check(S, true, "HEARTBEAT LAND (9), EXTENDED_SYS_STATE LANDING");

    r = await link.command(CMD.COMPONENT_ARM_DISARM, [0, 21196]);
    check(S, r === 0, "forced disarm (21196) in the air ACCEPTED", `result ${r}`);
    await hb(link, (m) => (m.baseMode & 128) === 0, 3000, "disarmed");
    check(S, true, "HEARTBEAT disarmed");
  } catch (e) {
    check(S, false, "sequence aborted", e.message);
  } finally {
    clearInterval(att.timer);
    const code = await emu.stop();
    check(S, code === 0, "emulator quits with 0", `exit ${code}`);
    link.close();
  }
}

// ---------------------------------------------------------------- signing
async function signing() {
  const S = "signing";
  const key = randomBytes(32);
  const link = new Link(S, { key });
  const port = await link.bind();
  const emu = new Emulator(S, ["--autopilot", "px4", "--listen", "127.0.0.1:0", "--agent", `127.0.0.1:${port}`, "--signing-key", key.toString("hex")]);
  try {
    const ready = await emu.waitEvent((e) => e.event === "ready", 15000, "ready", 0);
    link.remote = { host: "127.0.0.1", port: ready.port };
    await hb(link, () => true, 5000, "first");
    const cmd = (k) => {
      const m = new common.CommandLong();
      Object.assign(m, { targetSystem: 1, targetComponent: 1, command: CMD.REQUEST_MESSAGE, confirmation: 0, _param1: 0, _param2: 0, _param3: 0, _param4: 0, _param5: 0, _param6: 0, _param7: 0 });
      return link.frame(m, k);
    };
    const noAck = async (buf, what, reason) => {
      const mark = emu.mark();
      const acked = link.waitMsg(MSG.COMMAND_ACK, () => true, 600, "ack").then(() => true, () => false);
      link.sendRaw(buf);
      const ev = await emu.waitEvent((e) => e.event === "rejected_unsigned", 3000, `rejected_unsigned (${what})`, mark);
      check(S, ev.reason === reason && !(await acked), `${what}: dropped, no COMMAND_ACK, rejected_unsigned ${reason}`, JSON.stringify(ev));
    };
    await noAck(cmd(null), "unsigned frame", "unsigned");
    await noAck(cmd(randomBytes(32)), "frame signed with another key", "bad_signature");
    const good = cmd(key);
    const ack = link.waitMsg(MSG.COMMAND_ACK, () => true, 3000, "COMMAND_ACK for the signed command");
    link.sendRaw(good);
    check(S, (await ack).m.result === 0, "correctly signed command ACCEPTED");
    await noAck(good, "replayed signed frame", "replayed_timestamp");
    await sleep(300);
    check(S, link.rxCount > 50 && link.unsigned === 0 && link.badSignature === 0, "everything it sends is signed with the key", `${link.rxCount} received, ${link.unsigned} unsigned, ${link.badSignature} bad`);
    check(S, link.nonIncreasingTs === 0, "its signature timestamps strictly increase", `${link.nonIncreasingTs} not increasing`);
  } catch (e) {
    check(S, false, "sequence aborted", e.message);
  } finally {
    const code = await emu.stop();
    check(S, code === 0, "emulator quits with 0", `exit ${code}`);
    link.close();
  }
}

// ---------------------------------------------------------------- PX4: no position, no RC, landing
async function px4Land() {
  const S = "px4-land";
  const link = new Link(S);
  const port = await link.bind();
  const emu = new Emulator(S, ["--autopilot", "px4", "--listen", "127.0.0.1:0", "--agent", `127.0.0.1:${port}`, "--no-rc", "--disarm-preflight", "1.5", "--yaw-rate-integrates"]);
  const att = link.attitudeStream();
  try {
    const ready = await emu.waitEvent((e) => e.event === "ready", 15000, "ready", 0);
    link.remote = { host: "127.0.0.1", port: ready.port };
    link.heartbeats();
    await hb(link, () => true, 5000, "first");
    await sleep(SETTLE_MS);

    // COM_DISARM_PRFLT (1.5 s here): armed but never taking off.
    let r = await link.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 0, "arm in MANUAL ACCEPTED", `result ${r}`);
    const armed = await emu.waitEvent((e) => e.event === "armed", 3000, "armed", 0);
    const pre = await emu.waitEvent((e) => e.event === "disarmed", 3000, "disarmed (preflight)", 0);
    check(S, pre.reason === "preflight_timeout" && pre.t - armed.t > 1.4 && pre.t - armed.t < 1.7, "auto-disarm COM_DISARM_PRFLT after 1.5 s without take-off", JSON.stringify(pre));

    // SET_MODE OFFBOARD is acked as MAV_CMD_DO_SET_MODE.
    att.on = true;
    await sleep(1500);
    const sm = new common.SetMode();
    Object.assign(sm, { targetSystem: 1, baseMode: 1, customMode: PX4_MODE(6) });
    const smAck = link.waitMsg(MSG.COMMAND_ACK, (m) => m.command === CMD.DO_SET_MODE, 3000, "COMMAND_ACK(176) for SET_MODE");
    link.send(sm);
    check(S, (await smAck).m.result === 0, "SET_MODE OFFBOARD -> COMMAND_ACK(DO_SET_MODE) ACCEPTED", why(emu));
    await hb(link, (m) => m.customMode === PX4_MODE(6), 3000, "OFFBOARD");
    r = await link.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 0, "arm in OFFBOARD ACCEPTED", `result ${r} ${why(emu)}`);
    att.holdZ = -1;
    await link.waitMsg(MSG.LOCAL_POSITION_NED, (m) => m.z < -0.8, 3000, "z < -0.8");
    // --yaw-rate-integrates: q gives roll/pitch, the yaw target integrates body_yaw_rate.
    att.typeMask = 3;
    att.yawRate = 0.5;
    await sleep(1000);
    att.yawRate = 0;
    await sleep(200);
    const yaw = link.last[MSG.ATTITUDE].m.yaw;
    check(S, Math.abs(yaw - 0.5) < 0.08, "--yaw-rate-integrates: 0.5 rad/s for 1 s turns ~0.5 rad", `yaw ${yaw.toFixed(3)}`);

    // Set-points stop, no position estimate, no RC: the fallback chain ends in Land.
    const mark = emu.mark();
    att.on = false;
    await hb(link, (m) => m.customMode === PX4_MODE(4, 6), 3000, "AUTO.LAND after set-point loss");
    const lost = await emu.waitEvent((e) => e.event === "setpoint_stream_lost", 3000, "setpoint_stream_lost", mark);
    check(S, lost.action === "failsafe:AUTO.LAND", "no position estimate, no RC: OFFBOARD loss -> AUTO.LAND", JSON.stringify(lost));
    await link.waitMsg(MSG.EXTENDED_SYS_STATE, (m) => m.landedState === 4, 3000, "LANDING");
    check(S, true, "EXTENDED_SYS_STATE LANDING");
    const ground = await emu.waitEvent((e) => e.event === "landed_state" && e.state === "ON_GROUND", 6000, "ON_GROUND", mark);
    const dis = await emu.waitEvent((e) => e.event === "disarmed", 3000, "disarmed (landed)", mark);
    check(S, dis.reason === "landed" && dis.t - ground.t > 1.9 && dis.t - ground.t < 2.3, "auto-disarm COM_DISARM_LAND 2 s after landing", `${JSON.stringify(dis)} landed at ${ground.t}`);
    await hb(link, (m) => (m.baseMode & 128) === 0, 3000, "disarmed");
  } catch (e) {
    check(S, false, "sequence aborted", e.message);
  } finally {
    clearInterval(att.timer);
    const code = await emu.stop();
    check(S, code === 0, "emulator quits with 0", `exit ${code}`);
    link.close();
  }
}

// ---------------------------------------------------------------- PX4: position offboard on ODOMETRY
async function px4Position() {
  const S = "px4-position";
  const link = new Link(S);
  const port = await link.bind();
  const emu = new Emulator(S, ["--autopilot", "px4", "--listen", "127.0.0.1:0", "--agent", `127.0.0.1:${port}`]);
  const pos = link.positionStream();
  const odom = link.visionEcho({ odometry: true });
  try {
    const ready = await emu.waitEvent((e) => e.event === "ready", 15000, "ready", 0);
    link.remote = { host: "127.0.0.1", port: ready.port };
    link.heartbeats();
    await hb(link, () => true, 5000, "first");
    await sleep(SETTLE_MS);
    odom.on = true;
    await emu.waitEvent((e) => e.event === "position_estimate" && e.valid, 3000, "position_estimate valid (ODOMETRY)", 0);
    check(S, true, "ODOMETRY (LOCAL_NED) gives a position estimate");
    pos.on = true;
    await sleep(1500);
    let r = await link.command(CMD.DO_SET_MODE, [1, 6, 0]);
    check(S, r === 0, "OFFBOARD with position set-points and a position estimate ACCEPTED", `result ${r} ${why(emu)}`);
    r = await link.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 0, "arm ACCEPTED", `result ${r} ${why(emu)}`);
    const hov = await link.waitMsg(MSG.LOCAL_POSITION_NED, (m) => Math.abs(m.z + 1) < 0.1 && Math.abs(m.vz) < 0.2, 5000, "hover at z = -1");
    check(S, Math.hypot(hov.m.x, hov.m.y) < 0.1, "flies to the position set-point (0, 0, -1)", `(${hov.m.x.toFixed(2)}, ${hov.m.y.toFixed(2)}, ${hov.m.z.toFixed(2)})`);
    pos.pos = [1, 0.5, -1];
    pos.yaw = 0.5;
    const moved = await link.waitMsg(MSG.LOCAL_POSITION_NED, (m) => Math.abs(m.x - 1) < 0.1 && Math.abs(m.y - 0.5) < 0.1, 4000, "at (1, 0.5)");
    check(S, Math.abs(moved.m.z + 1) < 0.15, "moves to (1, 0.5, -1)", `z ${moved.m.z.toFixed(2)}`);
    const yaw = link.last[MSG.ATTITUDE].m.yaw;
    check(S, Math.abs(yaw - 0.5) < 0.05, "yaw follows the set-point's yaw (0.5 rad)", `yaw ${yaw.toFixed(3)}`);

    // NAV_LAND: descends holding the position, then COM_DISARM_LAND.
    const mark = emu.mark();
    r = await link.command(CMD.NAV_LAND);
    check(S, r === 0, "NAV_LAND ACCEPTED", `result ${r}`);
    await hb(link, (m) => m.customMode === PX4_MODE(4, 6), 3000, "AUTO.LAND");
    pos.on = false;
    const dis = await emu.waitEvent((e) => e.event === "disarmed", 6000, "disarmed after landing", mark);
    const lp = link.last[MSG.LOCAL_POSITION_NED].m;
    check(S, dis.reason === "landed" && Math.abs(lp.x - 1) < 0.15 && Math.abs(lp.y - 0.5) < 0.15 && lp.z === 0, "lands where it was and auto-disarms", `${dis.reason} at (${lp.x.toFixed(2)}, ${lp.y.toFixed(2)}, ${lp.z.toFixed(2)})`);
  } catch (e) {
    check(S, false, "sequence aborted", e.message);
  } finally {
    clearInterval(pos.timer);
    const code = await emu.stop();
    check(S, code === 0, "emulator quits with 0", `exit ${code}`);
    link.close();
  }
}

// ---------------------------------------------------------------- parameters, climb-rate thrust, pilot fallbacks
async function misc() {
  const S = "misc";
  const linkA = new Link(`${S}-ardupilot`);
  const portA = await linkA.bind();
  const linkP = new Link(`${S}-px4`);
  const portP = await linkP.bind();
  const emuA = new Emulator(S, ["--autopilot", "ardupilot", "--listen", "127.0.0.1:0", "--agent", `127.0.0.1:${portA}`]);
  const emuP = new Emulator(S, ["--autopilot", "px4", "--listen", "127.0.0.1:0", "--agent", `127.0.0.1:${portP}`]);
  const att = linkA.attitudeStream();
  const paramSet = (link, name, value, type) => {
    const m = new common.ParamSet();
    Object.assign(m, { targetSystem: 1, targetComponent: 1, paramId: name, paramValue: value, paramType: type });
    const reply = link.waitMsg(MSG.PARAM_VALUE, (v) => v.paramId === name, 3000, `PARAM_VALUE ${name}`);
    link.send(m);
    return reply;
  };
  try {
    const [rA, rP] = await Promise.all([emuA, emuP].map((e) => e.waitEvent((x) => x.event === "ready", 15000, "ready", 0)));
    linkA.remote = { host: "127.0.0.1", port: rA.port };
    linkP.remote = { host: "127.0.0.1", port: rP.port };
    linkA.heartbeats();
    linkP.heartbeats();
    await Promise.all([hb(linkA, () => true, 5000, "first"), hb(linkP, () => true, 5000, "first")]);
    await sleep(SETTLE_MS);

    // PX4 encodes an INT32 parameter byte-wise in the float.
    const b = Buffer.alloc(4);
    b.writeInt32LE(4, 0);
    const pv = (await paramSet(linkP, "COM_OBL_RC_ACT", b.readFloatLE(0), common.MavParamType.INT32)).m;
    b.writeFloatLE(pv.paramValue, 0);
    check(S, b.readInt32LE(0) === 4 && pv.paramType === common.MavParamType.INT32, "PX4 PARAM_SET COM_OBL_RC_ACT = 4, byte-wise INT32 encoding", `${b.readInt32LE(0)}`);
    // PX4: the pilot selects Position without a position estimate -> Altitude.
    emuP.control({ cmd: "pilot_mode", mode: "POSCTL" });
    await hb(linkP, (m) => m.customMode === PX4_MODE(2), 3000, "ALTCTL");
    const ev = await emuP.waitEvent((e) => e.event === "mode" && e.mode === "ALTCTL", 3000, "mode ALTCTL", 0);
    check(S, ev.requested === "POSCTL", "PX4 pilot_mode POSCTL without a position estimate falls back to ALTCTL", JSON.stringify(ev));

    // ArduPilot: GUID_OPTIONS 0 -> thrust is a climb rate.
    const go = (await paramSet(linkA, "GUID_OPTIONS", 0, common.MavParamType.INT32)).m;
    check(S, go.paramValue === 0, "ArduPilot PARAM_SET GUID_OPTIONS = 0", `${go.paramValue}`);
    const m0 = emuA.mark();
    emuA.control({ cmd: "pilot_mode", mode: "LOITER" });
    const ref = await emuA.waitEvent((e) => e.event === "refused" && e.what === "mode", 3000, "refused LOITER", m0);
    await sleep(200);
    check(S, /requires position/.test(ref.reason) && linkA.last[MSG.HEARTBEAT].m.customMode === 0, "ArduPilot pilot_mode LOITER without a position estimate refused, stays STABILIZE", ref.reason);
    let r = await linkA.command(CMD.DO_SET_MODE, [1, 20]);
    check(S, r === 0, "GUIDED_NOGPS ACCEPTED", `result ${r}`);
    r = await linkA.command(CMD.COMPONENT_ARM_DISARM, [1]);
    check(S, r === 0, "arm ACCEPTED", `result ${r}`);
    att.thrust = 0.75; // climb at (0.75 - 0.5) * 2 * 2.5 m/s = 1.25 m/s
    att.on = true;
    await sleep(1500);
    const vzUp = linkA.last[MSG.LOCAL_POSITION_NED].m.vz;
    check(S, Math.abs(vzUp + 1.25) < 0.15, "thrust 0.75 without GUID_OPTIONS bit 3: climbs at 1.25 m/s (WPNAV_SPEED_UP 2.5 m/s)", `vz ${vzUp.toFixed(2)}`);
    att.thrust = 0.5;
    await sleep(1000);
    const vzHold = linkA.last[MSG.LOCAL_POSITION_NED].m.vz;
    check(S, Math.abs(vzHold) < 0.1, "thrust 0.5: holds altitude (zero climb)", `vz ${vzHold.toFixed(2)}`);
    r = await linkA.command(CMD.COMPONENT_ARM_DISARM, [0, 21196]);
    check(S, r === 0, "forced disarm ACCEPTED", `result ${r}`);
  } catch (e) {
    check(S, false, "sequence aborted", e.message);
  } finally {
    clearInterval(att.timer);
    const codes = await Promise.all([emuA.stop(), emuP.stop()]);
    check(S, codes.every((c) => c === 0), "emulators quit with 0", `exit ${codes}`);
    linkA.close();
    linkP.close();
  }
}

const started = Date.now();
await Promise.all([px4(), ardupilot(), signing(), px4Land(), px4Position(), misc()]);
const secs = ((Date.now() - started) / 1000).toFixed(1);
if (failures.length) {
  console.log("\nFailed:");
  for (const f of failures) console.log(`  ${f}`);
}
console.log(`emulator self-test took ${secs} s`);
console.log(`selftest: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
