#!/usr/bin/env node
// node tools/bridge-check/check.mjs [--count N] [--timeout S] [--topic TOPIC ...] URL
//
// Connects Foxglove's own WebSocket client (@foxglove/ws-protocol's FoxgloveClient, over the
// `ws` package, since node 20 has no global WebSocket) to `rimp bridge` at URL (e.g.
// ws://127.0.0.1:8765), checks the serverInfo and the advertised channels, subscribes to each
// TOPIC (default: rt/rimp/robot/state and rimp/scene) and decodes N messages of each (default 5):
// CDR channels with @foxglove/omgidl-serialization (their advertised omgidl schema), JSON
// channels with JSON.parse, a foxglove.SceneUpdate scene checked for its entities.
// Prints one JSON line of what it saw. Exit 0 when every topic delivered N decodable messages,
// 1 when something was wrong or missing before the timeout (default 30 s), 2 on bad usage.
import wsProtocol from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

function usage(why) {
  process.stderr.write(`bridge-check: ${why} (usage: node tools/bridge-check/check.mjs [--count N] [--timeout S] [--topic TOPIC ...] URL)\n`);
  process.exit(2);
}

const args = process.argv.slice(2);
let url;
let count = 5;
let timeout = 30;
const topics = [];
for (let i = 0; i < args.length; ++i) {
  const a = args[i];
  if (a === "--count") count = Number(args[++i]);
  else if (a === "--timeout") timeout = Number(args[++i]);
  else if (a === "--topic") topics.push(args[++i] ?? usage("--topic needs a name"));
  else if (a.startsWith("--") || url !== undefined) usage(`unknown argument '${a}'`);
  else url = a;
}
if (url === undefined) usage("which URL?");
if (!(Number.isInteger(count) && count > 0)) usage("--count must be a positive integer");
if (!(timeout > 0)) usage("--timeout must be a positive number of seconds");
if (topics.length === 0) topics.push("rt/rimp/robot/state", "rimp/scene");

const report = { url, server: null, channels: 0, topics: {} };
for (const t of topics) report.topics[t] = { received: 0, decoded: 0, first: null };

function fail(why) {
  report.ok = false;
  report.error = why;
  process.stdout.write(JSON.stringify(report) + "\n");
  process.stderr.write(`bridge-check: ${url}: ${why}\n`);
  process.exit(1);
}

const timer = setTimeout(() => {
  const missing = topics.filter((t) => report.topics[t].decoded < count);
  fail(`after ${timeout} s: ${missing.map((t) => `${t} ${report.topics[t].decoded} of ${count}`).join(", ")} messages`);
}, timeout * 1000);

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const bySubscription = new Map();  // subscription id -> { topic, decode }

client.on("error", (e) => fail(`connection error: ${e?.message ?? e}`));
client.on("close", () => {
  if (report.ok === undefined) fail("the server closed the connection");
});
client.on("serverInfo", (info) => {
  report.server = info.name;
});
client.on("status", (s) => process.stderr.write(`bridge-check: server status (level ${s.level}): ${s.message}\n`));
client.on("advertise", (channels) => {
  report.channels += channels.length;
  for (const topic of topics) {
    const ch = channels.find((c) => c.topic === topic);
    if (!ch) continue;
    let decode;
    if (ch.encoding === "cdr") {
      if (ch.schemaEncoding !== "omgidl") fail(`${topic}: CDR with schemaEncoding ${ch.schemaEncoding}, not omgidl`);
      let reader;
      try {
        reader = new MessageReader(ch.schemaName, parseIDL(ch.schema));
      } catch (e) {
        fail(`${topic}: its omgidl schema ${ch.schemaName} does not give a reader: ${e.message}`);
      }
      decode = (bytes) => {
        const m = reader.readMessage(bytes);
        if (typeof m.header?.seq !== "bigint" || !(m.header.seq > 0n)) throw new Error("no header.seq > 0");
        return m;
      };
    } else if (ch.encoding === "json") {
      if (ch.schemaName === "foxglove.SceneUpdate") {
        try {
          const schema = JSON.parse(ch.schema);
          if (schema.title !== "foxglove.SceneUpdate") throw new Error(`title ${schema.title}`);
        } catch (e) {
          fail(`${topic}: its schema is not Foxglove's SceneUpdate JSON schema (${e.message})`);
        }
      }
      const text = new TextDecoder("utf-8", { fatal: true });
      decode = (bytes) => {
        const m = JSON.parse(text.decode(bytes));
        if (ch.schemaName === "foxglove.SceneUpdate") {
          if (!Array.isArray(m.entities) || !Array.isArray(m.deletions)) throw new Error("no entities/deletions arrays");
          for (const e of m.entities) {
            if (typeof e.id !== "string" || e.frame_id !== "world" || !Array.isArray(e.lines)) {
              throw new Error(`entity ${JSON.stringify(e.id)} lacks id, frame_id "world" or lines`);
            }
          }
          if (!m.entities.some((e) => e.id === "robot")) throw new Error("no robot entity");
        }
        return m;
      };
    } else {
      fail(`${topic}: encoding ${ch.encoding}`);
    }
    bySubscription.set(client.subscribe(ch.id), { topic, decode });
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const sub = bySubscription.get(subscriptionId);
  if (!sub) fail(`a message for subscription ${subscriptionId}, which this client never made`);
  const t = report.topics[sub.topic];
  t.received += 1;
  let m;
  try {
    m = sub.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  } catch (e) {
    fail(`${sub.topic}: message ${t.received} does not decode: ${e.message}`);
  }
  t.decoded += 1;
  if (t.first === null) {
    t.first = JSON.parse(JSON.stringify(m, (k, v) => (typeof v === "bigint" ? Number(v) : v)));
    if (sub.topic === "rimp/scene") t.first = { entities: t.first.entities.map((e) => e.id) };
    t.timestamp_ns = timestamp.toString();
  }
  if (topics.every((x) => report.topics[x].decoded >= count)) {
    clearTimeout(timer);
    report.ok = true;
    process.stdout.write(JSON.stringify(report) + "\n");
    client.close();
    process.exit(0);
  }
});
