// Connects to railtwin-foxglove with Foxglove's reference client (@foxglove/ws-protocol),
// parses every advertised schema with @foxglove/omgidl-parser, subscribes to every channel,
// decodes each message with @foxglove/omgidl-serialization and writes them as JSON lines:
//   {"topic": ..., "timestamp_ns": ..., "message": {...}}
// Usage: node ws-check.mjs ws://127.0.0.1:8765 SECONDS OUT.jsonl
// Prints per topic the messages received and their rate over the window from the first message
// to the end of SECONDS. Exit 1 on any schema or decoding error. A manual check (npm packages,
// docs/foxglove.md): never part of the build or the tests.
import fs from "node:fs";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";
import { readerFor, toJson } from "./decode.mjs";

const { FoxgloveClient } = wsProtocol;  // a CommonJS package

const [url, secondsText, outPath] = process.argv.slice(2);
if (!url || !secondsText || !outPath) {
  console.error("usage: node ws-check.mjs URL SECONDS OUT.jsonl");
  process.exit(2);
}
const out = fs.createWriteStream(outPath);
const client = new FoxgloveClient({
  ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
const bySubscription = new Map();
const counts = new Map();
let errors = 0;
let first = 0;
let timeFrames = 0;
client.on("serverInfo", (info) => console.log("serverInfo", JSON.stringify(info)));
client.on("status", (s) => console.log("status", JSON.stringify(s)));
client.on("time", () => ++timeFrames);
client.on("error", (e) => {
  console.error("error", e);
  errors++;
});
client.on("advertise", (channels) => {
  for (const ch of channels) {
    try {
      const reader = readerFor(ch.schemaName, ch.schema);
      const id = client.subscribe(ch.id);
      bySubscription.set(id, { topic: ch.topic, reader });
      console.log(`advertised ${ch.topic} ${ch.encoding}/${ch.schemaEncoding} ${ch.schemaName}: schema parsed`);
    } catch (e) {
      console.error(`${ch.topic}: ${e.message}`);
      errors++;
    }
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const sub = bySubscription.get(subscriptionId);
  if (!sub) {
    errors++;
    return;
  }
  if (first === 0) first = Date.now();
  try {
    const message = sub.reader.readMessage(data);
    out.write(toJson({ topic: sub.topic, timestamp_ns: timestamp.toString(), message }) + "\n");
    counts.set(sub.topic, (counts.get(sub.topic) ?? 0) + 1);
  } catch (e) {
    console.error(`${sub.topic}: cannot decode: ${e.message}`);
    errors++;
  }
});
setTimeout(() => {
  client.close();
  const span = first ? (Date.now() - first) / 1000 : 0;
  for (const [topic, n] of counts) {
    console.log(`${topic}: ${n} messages, ${(n / Math.max(span, 1e-9)).toFixed(0)}/s over ${span.toFixed(2)} s`);
  }
  console.log(`time frames: ${timeFrames}; errors: ${errors}`);
  out.end(() => process.exit(errors ? 1 : 0));
}, Number(secondsText) * 1000);
