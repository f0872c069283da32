// Opens an MCAP file with the official TypeScript reader (McapIndexedReader) and prints, as
// one JSON object, the message count per topic it reads back, the Statistics record's counts
// and whether every message's data parses as JSON. Exit 1 if the file does not open or a
// message does not parse. Usage: node check.mjs FILE.mcap
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";

const path = process.argv[2];
if (!path) {
  console.error("usage: node check.mjs FILE.mcap");
  process.exit(2);
}
const handle = await open(path, "r");
try {
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers: await loadDecompressHandlers(),
  });
  const decoder = new TextDecoder("utf-8", { fatal: true });
  const topics = {};
  const schemas = {};
  let badJson = 0;
  let jpegs = 0;
  let lastLogTime = -1n;
  let outOfOrder = 0;
  for await (const message of reader.readMessages()) {
    const channel = reader.channelsById.get(message.channelId);
    const topic = channel.topic;
    topics[topic] = (topics[topic] ?? 0) + 1;
    const schema = reader.schemasById.get(channel.schemaId);
    schemas[topic] = schema ? schema.name : "";
    if (message.logTime < lastLogTime) outOfOrder++;
    lastLogTime = message.logTime;
    try {
      const value = JSON.parse(decoder.decode(message.data));
      if (schema?.name === "foxglove.CompressedImage") {
        const bytes = Buffer.from(value.data, "base64");
        if (bytes[0] === 0xff && bytes[1] === 0xd8) jpegs++;
      }
    } catch {
      badJson++;
    }
  }
  const statistics = {};
  for (const [id, count] of reader.statistics?.channelMessageCounts ?? []) {
    statistics[reader.channelsById.get(id).topic] = Number(count);
  }
  const result = {
    topics,
    schemas,
    statistics,
    chunks: reader.chunkIndexes.length,
    compression: [...new Set(reader.chunkIndexes.map((c) => c.compression))],
    metadata: reader.metadataIndexes.map((m) => m.name),
    bad_json: badJson,
    jpeg_images: jpegs,
    out_of_order: outOfOrder,
  };
  console.log(JSON.stringify(result));
  process.exit(badJson === 0 ? 0 : 1);
} catch (error) {
  console.error(`mcap-check: ${path}: ${error.message ?? error}`);
  process.exit(1);
} finally {
  await handle.close();
}
