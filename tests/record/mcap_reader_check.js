// Opens an MCAP bag written by `swarmsight record` with readers nobody here
// wrote: @mcap/core's *indexed* reader (it starts from the footer and uses the
// summary: statistics, schemas, channels, chunk indexes, message indexes, so
// these must be right) and decodes every message with Foxglove's ROS 2 CDR
// decoder (@foxglove/rosmsg2-serialization), built from the definition stored
// in the file's schema only (@foxglove/rosmsg parses it).
//
//   node tests/record/mcap_reader_check.js FILE.mcap [TOPIC ...]
//
// with NODE_PATH pointing at the node_modules that `npm ci` made from
// tests/record/package-lock.json (record_test does this through the
// record_npm_readers ctest fixture). Prints one JSON object: header, statistics,
// summary counts, schemas, channels, the messages per topic as the indexed
// reader gives them, every decode failure, and all decoded messages of the
// TOPICs named on the command line (BigInt as strings, typed arrays as arrays).
"use strict";
const fs = require("fs");
const { McapIndexedReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const { loadDecompressHandlers } = require("@mcap/support");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

function plain(v) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") {
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k] = plain(x);
    return o;
  }
  return v;
}

async function main() {
  const [file, ...dump] = process.argv.slice(2);
  const fh = await fs.promises.open(file, "r");
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(fh),
    decompressHandlers: await loadDecompressHandlers(),
  });
  const out = {
    header: reader.header,
    statistics: reader.statistics && {
      messageCount: String(reader.statistics.messageCount),
      chunkCount: reader.statistics.chunkCount,
      channelCount: reader.statistics.channelCount,
      schemaCount: reader.statistics.schemaCount,
      metadataCount: reader.statistics.metadataCount,
      messageStartTime: String(reader.statistics.messageStartTime),
      messageEndTime: String(reader.statistics.messageEndTime),
      channelMessageCounts: Object.fromEntries(
        [...reader.statistics.channelMessageCounts].map(([id, n]) => [reader.channelsById.get(id).topic, String(n)]),
      ),
    },
    chunkIndexes: reader.chunkIndexes.length,
    chunkCompression: [...new Set(reader.chunkIndexes.map((c) => c.compression))],
    summaryOffsetOpcodes: [...reader.summaryOffsetsByOpcode.keys()].sort((a, b) => a - b),
    metadataIndexes: reader.metadataIndexes.map((m) => m.name),
    schemas: [...reader.schemasById.values()].map((s) => ({ name: s.name, encoding: s.encoding, bytes: s.data.length })),
    channels: [...reader.channelsById.values()].map((c) => ({
      topic: c.topic,
      messageEncoding: c.messageEncoding,
      schema: reader.schemasById.get(c.schemaId)?.name,
      metadata: Object.fromEntries(c.metadata),
    })),
    read: {},
    decoded: {},
    decodeErrors: [],
    messages: {},
    outOfOrder: 0,
  };
  for await (const m of reader.readMetadata({ name: "rosbag2" }))
    out.rosbag2Metadata = m.metadata.get("serialized_metadata");

  // One decoder per schema, from nothing but the schema's own text.
  const decoders = new Map();
  for (const [id, s] of reader.schemasById) {
    if (s.encoding !== "ros2msg") continue;
    try {
      decoders.set(id, new MessageReader(parse(new TextDecoder().decode(s.data), { ros2: true })));
    } catch (e) {
      out.decodeErrors.push({ schema: s.name, error: String(e) });
    }
  }
  let last = -1n;
  for await (const m of reader.readMessages()) {
    const ch = reader.channelsById.get(m.channelId);
    out.read[ch.topic] = (out.read[ch.topic] ?? 0) + 1;
    if (m.logTime < last) out.outOfOrder++;
    last = m.logTime;
    const dec = decoders.get(ch.schemaId);
    if (!dec) continue;
    try {
      const v = dec.readMessage(m.data);
      out.decoded[ch.topic] = (out.decoded[ch.topic] ?? 0) + 1;
      if (dump.includes(ch.topic)) (out.messages[ch.topic] ??= []).push(plain(v));
    } catch (e) {
      out.decodeErrors.push({ topic: ch.topic, error: String(e) });
    }
  }
  await fh.close();
  console.log(JSON.stringify(out, (k, v) => (typeof v === "bigint" ? v.toString() : v)));
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
