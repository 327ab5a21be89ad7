// Reads an MCAP file with Foxglove's own readers: @mcap/core's stream reader (every record,
// CRCs validated) and indexed reader (summary, chunk and message indexes, CRCs validated, in
// log-time order, as Foxglove Studio reads it), parses each channel's omgidl schema and decodes
// every message (@foxglove/omgidl-parser, @foxglove/omgidl-serialization). Writes the decoded
// messages as JSON lines {"topic", "log_time_ns", "publish_time_ns", "message"} and prints the
// channels, counts and the time line (statistics start, end, duration).
// Usage: node mcap-check.mjs FILE.mcap OUT.jsonl. Exit 1 on any error.
import fs from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { readerFor, toJson } from "./decode.mjs";

const [path, outPath] = process.argv.slice(2);
if (!path || !outPath) {
  console.error("usage: node mcap-check.mjs FILE.mcap OUT.jsonl");
  process.exit(2);
}
const bytes = fs.readFileSync(path);

// 1. Stream reader: every record in file order, CRCs checked.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
let records = 0;
let streamMessages = 0;
for (let r; (r = stream.nextRecord()); ) {
  records++;
  if (r.type === "Message") streamMessages++;
}
if (!stream.done()) throw new Error("stream reader: file not complete");
console.log(`stream reader: ${records} records, ${streamMessages} messages, CRCs valid`);

// 2. Indexed reader, as Foxglove Studio opens a file.
const readable = {
  size: async () => BigInt(bytes.byteLength),
  read: async (offset, length) =>
    new Uint8Array(bytes.buffer, bytes.byteOffset + Number(offset), Number(length)),
};
const reader = await McapIndexedReader.Initialize({ readable });
const st = reader.statistics;
for (const [id, ch] of reader.channelsById) {
  const schema = reader.schemasById.get(ch.schemaId);
  const text = new TextDecoder().decode(schema.data);
  readerFor(schema.name, text);
  console.log(`channel ${id} ${ch.topic} ${ch.messageEncoding}/${schema.encoding} ${schema.name}: schema parsed, ${st.channelMessageCounts.get(id)} messages`);
}
const out = fs.createWriteStream(outPath);
let n = 0;
let previous = -1n;
let errors = 0;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const ch = reader.channelsById.get(m.channelId);
  const schema = reader.schemasById.get(ch.schemaId);
  const dec = readerFor(schema.name, new TextDecoder().decode(schema.data));
  if (m.logTime < previous) errors++;  // the indexed reader must give log-time order
  previous = m.logTime;
  try {
    const message = dec.readMessage(m.data);
    out.write(toJson({ topic: ch.topic, log_time_ns: m.logTime.toString(),
                       publish_time_ns: m.publishTime.toString(), message }) + "\n");
    n++;
  } catch (e) {
    console.error(`${ch.topic}: cannot decode: ${e.message}`);
    errors++;
  }
}
await new Promise((resolve) => out.end(resolve));
const s = Number(st.messageStartTime) / 1e9;
const e = Number(st.messageEndTime) / 1e9;
console.log(`indexed reader: ${n} messages decoded of ${st.messageCount}; timeline ${s} s to ${e} s, duration ${(e - s).toFixed(6)} s; errors ${errors}`);
process.exit(errors || n !== Number(st.messageCount) || n !== streamMessages ? 1 : 0);
