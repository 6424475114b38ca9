#!/usr/bin/env node
// node tools/mcap-check/check.mjs [--json] [--compare TOPIC=FILE.jsonl ...] FILE.mcap
//
// Reads an MCAP file with Foxglove's @mcap/core, an implementation independent of rimp's own
// (common/mcap), twice:
//   - McapIndexedReader: footer, summary (with its CRC), chunk indexes, message indexes, then
//     every message through the indexes, each chunk's CRC checked;
//   - McapStreamReader: every record front to back, chunk CRCs checked, up to the footer and
//     trailing magic;
// plus the data-section CRC of the DataEnd record (neither reader checks that one), JSON parsing
// of "jsonschema" schemas and "json" messages, and the summary's Statistics against what was
// read. Channels with message encoding "cdr" need a schema with encoding "omgidl" (the IDL text,
// parsed with @foxglove/omgidl-parser; the schema name is the root type); every one of their
// messages is decoded with @foxglove/omgidl-serialization's MessageReader.
// --compare TOPIC=FILE.jsonl (repeatable): FILE holds JSON lines of messages on TOPIC (what
// `rimp echo TOPIC` prints); each line must match a message of the recording with the same
// header (seq and stamp), decoded and turned into the same JSON form (enums by name), field by
// field. Prints counts per channel, the encodings and the time range; `--json` prints the same as
// one JSON object instead.
//
// Exit codes: 0 the file passed every check, 1 it did not (the message says what and where),
// 2 bad usage or the file cannot be read.
import { readFileSync } from "node:fs";

import { crc32 } from "@foxglove/crc";
import { McapIndexedReader, McapStreamReader, VERSION as coreVersion } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

class CheckError extends Error {}

function usage(why) {
  process.stderr.write(`mcap-check: ${why} (usage: node tools/mcap-check/check.mjs [--json] [--compare TOPIC=FILE.jsonl ...] FILE.mcap)\n`);
  process.exit(2);
}

// McapIndexedReader reads through an IReadable (size + random-access reads); the file is held
// in one Buffer, so reads are views into it. A read past the end is an error, as from a file.
function bufferReadable(buffer) {
  return {
    size: async () => BigInt(buffer.byteLength),
    read: async (offset, size) => {
      if (offset < 0n || size < 0n || offset + size > BigInt(buffer.byteLength)) {
        throw new CheckError(
          `read of ${size} bytes at offset ${offset} runs past the end of the file (${buffer.byteLength} bytes)`,
        );
      }
      return buffer.subarray(Number(offset), Number(offset + size));
    },
  };
}

const utf8 = new TextDecoder("utf-8", { fatal: true });

function checkJson(what, bytes) {
  let text;
  try {
    text = utf8.decode(bytes);
  } catch {
    throw new CheckError(`${what}: not valid UTF-8`);
  }
  try {
    JSON.parse(text);
  } catch (e) {
    throw new CheckError(`${what}: not valid JSON (${e.message})`);
  }
}

// One decoder per omgidl schema: the parsed definitions and a MessageReader of the root type.
function omgidlDecoder(schema) {
  let text;
  try {
    text = utf8.decode(schema.data);
  } catch {
    throw new CheckError(`schema ${schema.id} (${schema.name}): not valid UTF-8`);
  }
  let definitions;
  try {
    definitions = parseIDL(text);
  } catch (e) {
    throw new CheckError(`schema ${schema.id} (${schema.name}): the omgidl text does not parse: ${e.message}`);
  }
  const byName = new Map(definitions.map((d) => [d.name, d]));
  if (byName.get(schema.name)?.aggregatedKind !== "struct") {
    throw new CheckError(`schema ${schema.id}: its name ${schema.name} is not a struct its IDL defines`);
  }
  let reader;
  try {
    reader = new MessageReader(schema.name, definitions);
  } catch (e) {
    throw new CheckError(`schema ${schema.id} (${schema.name}): no reader for it: ${e.message}`);
  }
  return { root: schema.name, byName, reader };
}

// A decoded message in the JSON form of rimp::dds::toJson: enums by name, arrays as arrays,
// 64-bit integers as numbers.
function toPlainJson(decoder, value, typeName = decoder.root) {
  const def = decoder.byName.get(typeName);
  if (!def) throw new CheckError(`type ${typeName} is not in the schema`);
  const out = {};
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    const one = (x) => {
      if (f.enumType) {
        const e = decoder.byName.get(f.enumType);
        return e?.definitions.find((c) => c.value === x)?.name ?? x;
      }
      if (f.isComplex) return toPlainJson(decoder, x, f.type);
      return typeof x === "bigint" ? Number(x) : x;
    };
    const v = value[f.name];
    out[f.name] = f.isArray ? Array.from(v, one) : one(v);
  }
  return out;
}

// The first place where `actual` (decoded) departs from `expected` (rimp echo's JSON), or null.
function firstDifference(expected, actual, path = "") {
  if (typeof expected === "number" || expected === null) {
    // toJson writes a non-finite double as null.
    if (expected === null && typeof actual === "number" && !Number.isFinite(actual)) return null;
    return expected === actual ? null : `${path || "."}: ${JSON.stringify(expected)} in the JSON, ${actual} decoded`;
  }
  if (Array.isArray(expected)) {
    if (!Array.isArray(actual) || actual.length !== expected.length) {
      return `${path}: ${expected.length} elements in the JSON, ${Array.isArray(actual) ? actual.length : "no array"} decoded`;
    }
    for (let i = 0; i < expected.length; ++i) {
      const d = firstDifference(expected[i], actual[i], `${path}[${i}]`);
      if (d) return d;
    }
    return null;
  }
  if (typeof expected === "object") {
    if (typeof actual !== "object" || actual === null) return `${path}: an object in the JSON, ${actual} decoded`;
    for (const k of new Set([...Object.keys(expected), ...Object.keys(actual)])) {
      if (!(k in expected)) return `${path}.${k}: decoded but not in the JSON`;
      if (!(k in actual)) return `${path}.${k}: in the JSON but not decoded`;
      const d = firstDifference(expected[k], actual[k], `${path}.${k}`);
      if (d) return d;
    }
    return null;
  }
  return expected === actual ? null : `${path}: ${JSON.stringify(expected)} in the JSON, ${JSON.stringify(actual)} decoded`;
}

function newTally() {
  return { count: 0, start: undefined, end: undefined };
}
function tally(t, logTime) {
  t.count += 1;
  if (t.start === undefined || logTime < t.start) t.start = logTime;
  if (t.end === undefined || logTime > t.end) t.end = logTime;
}

async function readIndexed(buffer) {
  let reader;
  try {
    reader = await McapIndexedReader.Initialize({ readable: bufferReadable(buffer) });
  } catch (e) {
    throw new CheckError(`indexed read: ${e.message}`);
  }
  if (reader.dataSectionCrc !== undefined) {
    const crc = crc32(buffer.subarray(0, Number(reader.dataEndOffset)));
    if (crc !== reader.dataSectionCrc) {
      throw new CheckError(
        `indexed read: data section CRC ${crc} does not match DataEnd's ${reader.dataSectionCrc}: the data section is corrupt`,
      );
    }
  }
  const perChannel = new Map();
  const all = newTally();
  let previous;
  try {
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      if (!reader.channelsById.has(m.channelId)) {
        throw new CheckError(`message on channel ${m.channelId}, which the summary does not declare`);
      }
      // readMessages yields in log-time order across chunks; anything else is an index bug.
      if (previous !== undefined && m.logTime < previous) {
        throw new CheckError(`messages out of log-time order through the indexes (${m.logTime} after ${previous})`);
      }
      previous = m.logTime;
      if (!perChannel.has(m.channelId)) perChannel.set(m.channelId, newTally());
      tally(perChannel.get(m.channelId), m.logTime);
      tally(all, m.logTime);
    }
  } catch (e) {
    throw new CheckError(`indexed read: ${e.message}`);
  }
  return { reader, perChannel, all };
}

function readStreamed(buffer, compare) {
  const decoders = new Map();  // schema id -> omgidl decoder
  let decoded = 0;
  const reader = new McapStreamReader({ validateCrcs: true, includeChunks: true });
  const schemas = new Map();
  const channels = new Map();
  const perChannel = new Map();
  const all = newTally();
  let header;
  let chunks = 0;
  let dataEnd = false;
  let footer = false;
  // Fed in pieces, as from a pipe, so records that straddle two appends are exercised too.
  const piece = 64 * 1024;
  try {
    for (let at = 0; at < buffer.byteLength; at += piece) {
      reader.append(buffer.subarray(at, Math.min(at + piece, buffer.byteLength)));
      for (let r; (r = reader.nextRecord()); ) {
        switch (r.type) {
          case "Header":
            header = r;
            break;
          case "Schema":
            if (!dataEnd) {
              schemas.set(r.id, r);
              if (r.encoding === "jsonschema") checkJson(`schema ${r.id} (${r.name})`, r.data);
              if (r.encoding === "omgidl") decoders.set(r.id, omgidlDecoder(r));
            }
            break;
          case "Channel":
            if (!dataEnd) {
              if (r.schemaId !== 0 && !schemas.has(r.schemaId)) {
                throw new CheckError(`channel ${r.id} (${r.topic}) refers to schema ${r.schemaId}, not declared before it`);
              }
              if (r.messageEncoding === "cdr" && !decoders.has(r.schemaId)) {
                throw new CheckError(`channel ${r.id} (${r.topic}): CDR messages need an omgidl schema, it has ${schemas.get(r.schemaId)?.encoding ?? "none"}`);
              }
              channels.set(r.id, r);
            }
            break;
          case "Message": {
            const channel = channels.get(r.channelId);
            if (channel.messageEncoding === "json") {
              checkJson(`message on ${channel.topic} at log time ${r.logTime}`, r.data);
            } else if (channel.messageEncoding === "cdr") {
              const decoder = decoders.get(channel.schemaId);
              let message;
              try {
                message = decoder.reader.readMessage(r.data);
              } catch (e) {
                throw new CheckError(`message on ${channel.topic} (sequence ${r.sequence}, log time ${r.logTime}): not a CDR ${decoder.root}: ${e.message}`);
              }
              decoded += 1;
              const wanted = compare.get(channel.topic);
              if (wanted) {
                const plain = toPlainJson(decoder, message);
                const key = `${plain.header.seq}@${plain.header.stamp}`;
                const expected = wanted.lines.get(key);
                if (expected && !expected.matched) {
                  const d = firstDifference(expected.json, plain);
                  if (d) throw new CheckError(`${channel.topic} sequence ${plain.header.seq}: ${d}`);
                  expected.matched = true;
                }
              }
            }
            if (!perChannel.has(r.channelId)) perChannel.set(r.channelId, newTally());
            tally(perChannel.get(r.channelId), r.logTime);
            tally(all, r.logTime);
            break;
          }
          case "Chunk":
            chunks += 1;
            break;
          case "DataEnd":
            dataEnd = true;
            break;
          case "Footer":
            footer = true;
            break;
          default:
            break;
        }
      }
    }
  } catch (e) {
    throw new CheckError(`streamed read: ${e.message}`);
  }
  if (!reader.done() || !footer) {
    throw new CheckError(
      `streamed read: the file ends inside a record, before its Footer and trailing magic (${reader.bytesRemaining()} bytes left over): it is truncated, or a record length is corrupt`,
    );
  }
  if (!dataEnd) throw new CheckError("streamed read: no DataEnd record before the footer");
  return { header, schemas, channels, perChannel, all, chunks, decoded };
}

function sameChannel(a, b) {
  if (a.topic !== b.topic || a.schemaId !== b.schemaId || a.messageEncoding !== b.messageEncoding) return false;
  if (a.metadata.size !== b.metadata.size) return false;
  for (const [k, v] of a.metadata) if (b.metadata.get(k) !== v) return false;
  return true;
}

function crossCheck(indexed, streamed) {
  const r = indexed.reader;
  for (const [id, ch] of streamed.channels) {
    const summary = r.channelsById.get(id);
    if (!summary) throw new CheckError(`channel ${id} (${ch.topic}) is in the data section but not in the summary`);
    if (!sameChannel(summary, ch)) throw new CheckError(`channel ${id} differs between the data section and the summary`);
  }
  for (const [id, ch] of r.channelsById) {
    if (!streamed.channels.has(id)) throw new CheckError(`channel ${id} (${ch.topic}) is in the summary but not in the data section`);
  }
  // Messages outside chunks cannot be reached through chunk indexes: then only the streamed
  // read sees them, and the indexed comparison is left out (and said so).
  const indexedMessages = r.chunkIndexes.length > 0 || streamed.all.count === 0;
  if (r.chunkIndexes.length !== streamed.chunks) {
    throw new CheckError(`${r.chunkIndexes.length} chunk indexes in the summary, ${streamed.chunks} chunks in the file`);
  }
  if (indexedMessages) {
    for (const id of new Set([...indexed.perChannel.keys(), ...streamed.perChannel.keys()])) {
      const a = indexed.perChannel.get(id)?.count ?? 0;
      const b = streamed.perChannel.get(id)?.count ?? 0;
      if (a !== b) throw new CheckError(`channel ${id}: ${a} messages through the indexes, ${b} in the file`);
    }
  }
  const s = r.statistics;
  if (s) {
    if (s.messageCount !== BigInt(streamed.all.count)) {
      throw new CheckError(`Statistics say ${s.messageCount} messages, the file holds ${streamed.all.count}`);
    }
    if (s.chunkCount !== streamed.chunks) {
      throw new CheckError(`Statistics say ${s.chunkCount} chunks, the file holds ${streamed.chunks}`);
    }
    if (s.channelCount !== streamed.channels.size || s.schemaCount !== streamed.schemas.size) {
      throw new CheckError(
        `Statistics say ${s.schemaCount} schemas and ${s.channelCount} channels, the file declares ${streamed.schemas.size} and ${streamed.channels.size}`,
      );
    }
    for (const id of new Set([...s.channelMessageCounts.keys(), ...streamed.perChannel.keys()])) {
      const a = s.channelMessageCounts.get(id) ?? 0n;
      const b = BigInt(streamed.perChannel.get(id)?.count ?? 0);
      if (a !== b) throw new CheckError(`channel ${id}: Statistics say ${a} messages, the file holds ${b}`);
    }
    if (streamed.all.count > 0 && (s.messageStartTime !== streamed.all.start || s.messageEndTime !== streamed.all.end)) {
      throw new CheckError(
        `Statistics give the time range ${s.messageStartTime}..${s.messageEndTime} ns, the messages span ${streamed.all.start}..${streamed.all.end} ns`,
      );
    }
  }
  return indexedMessages;
}

async function main() {
  const args = process.argv.slice(2);
  let json = false;
  let file;
  const compare = new Map();  // topic -> { path, lines: Map("seq@stamp" -> { json, matched }) }
  for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    if (a === "--json") json = true;
    else if (a === "--compare") {
      const spec = args[++i] ?? usage("--compare needs TOPIC=FILE.jsonl");
      const eq = spec.indexOf("=");
      if (eq <= 0) usage(`--compare expects TOPIC=FILE.jsonl, not '${spec}'`);
      let topic = spec.slice(0, eq);
      if (!topic.startsWith("rt/")) topic = topic.startsWith("rimp/") ? `rt/${topic}` : `rt/rimp/${topic}`;
      const path = spec.slice(eq + 1);
      let text;
      try {
        text = readFileSync(path, "utf8");
      } catch (e) {
        process.stderr.write(`mcap-check: ${path}: cannot read: ${e.message}\n`);
        process.exit(2);
      }
      const lines = new Map();
      text.split("\n").forEach((line, n) => {
        if (line.trim() === "") return;
        let j;
        try {
          j = JSON.parse(line);
        } catch (e) {
          process.stderr.write(`mcap-check: ${path}:${n + 1}: not a JSON line (${e.message})\n`);
          process.exit(2);
        }
        if (j?.header?.seq === undefined) {
          process.stderr.write(`mcap-check: ${path}:${n + 1}: no header.seq\n`);
          process.exit(2);
        }
        lines.set(`${j.header.seq}@${j.header.stamp}`, { json: j, matched: false, line: n + 1 });
      });
      compare.set(topic, { path, lines });
    } else if (a.startsWith("--") || file !== undefined) usage(`unknown argument '${a}'`);
    else file = a;
  }
  if (file === undefined) usage("which file?");
  let buffer;
  try {
    buffer = readFileSync(file);
  } catch (e) {
    process.stderr.write(`mcap-check: ${file}: cannot read: ${e.message}\n`);
    process.exit(2);
  }

  // Both reads run even when one fails: what each of them says helps to place the damage.
  const failures = [];
  let indexed, streamed, indexedMessages;
  const attempt = async (read) => {
    try {
      return await read();
    } catch (e) {
      failures.push(e instanceof CheckError ? e.message : `${e.message ?? e} (from ${e.stack ?? "?"})`);
      return undefined;
    }
  };
  streamed = await attempt(async () => {
    const s = readStreamed(buffer, compare);
    for (const [topic, c] of compare) {
      const missing = [...c.lines.values()].filter((l) => !l.matched);
      if (c.lines.size === 0) throw new CheckError(`--compare ${topic}: ${c.path} holds no message`);
      if (missing.length > 0) {
        throw new CheckError(`--compare ${topic}: ${missing.length} of ${c.lines.size} messages of ${c.path} (first: line ${missing[0].line}) have no CDR message with the same header in the recording`);
      }
    }
    return s;
  });
  indexed = await attempt(() => readIndexed(buffer));
  if (streamed && indexed) indexedMessages = await attempt(async () => crossCheck(indexed, streamed));
  if (failures.length > 0) {
    for (const f of failures) process.stderr.write(`mcap-check: ${file}: FAILED: ${f}\n`);
    process.exit(1);
  }

  const r = indexed.reader;
  const schemaOf = (id) => streamed.schemas.get(id);
  const channels = [...streamed.channels.values()]
    .sort((a, b) => a.id - b.id)
    .map((ch) => ({
      id: ch.id,
      topic: ch.topic,
      message_encoding: ch.messageEncoding,
      schema_id: ch.schemaId,
      schema_name: schemaOf(ch.schemaId)?.name ?? "",
      schema_encoding: schemaOf(ch.schemaId)?.encoding ?? "",
      messages: streamed.perChannel.get(ch.id)?.count ?? 0,
      ...(indexedMessages ? { indexed_messages: indexed.perChannel.get(ch.id)?.count ?? 0 } : {}),
    }));
  const summary = {
    file,
    ok: true,
    reader: `@mcap/core ${coreVersion}`,
    bytes: buffer.byteLength,
    profile: streamed.header?.profile ?? "",
    library: streamed.header?.library ?? "",
    schemas: streamed.schemas.size,
    channels: channels.length,
    chunks: streamed.chunks,
    messages: streamed.all.count,
    decoded_cdr_messages: streamed.decoded,
    compared: Object.fromEntries([...compare].map(([t, c]) => [t, c.lines.size])),
    indexed_messages: indexedMessages ? indexed.all.count : null,
    statistics: r.statistics !== undefined,
    data_section_crc: r.dataSectionCrc !== undefined,
    summary_crc: r.footer.summaryCrc !== 0,
    start_ns: streamed.all.start?.toString() ?? null,
    end_ns: streamed.all.end?.toString() ?? null,
    schema_encodings: [...new Set([...streamed.schemas.values()].map((s) => s.encoding))].sort(),
    message_encodings: [...new Set(channels.map((c) => c.message_encoding))].sort(),
    per_channel: channels,
  };
  if (json) {
    process.stdout.write(JSON.stringify(summary, null, 2) + "\n");
    return;
  }
  const count = (n, what) => `${n} ${what}${n === 1 ? "" : "s"}`;
  const out = [];
  out.push(`${file}: OK (read with ${summary.reader}, indexed and streamed)`);
  out.push(`  library "${summary.library}", profile "${summary.profile}", ${summary.bytes} bytes`);
  out.push(
    `  ${count(summary.messages, "message")} in ${count(summary.chunks, "chunk")}, ${count(summary.channels, "channel")}, ${count(summary.schemas, "schema")}` +
      (indexedMessages ? "" : " (messages outside chunks: not reachable through indexes)"),
  );
  const seconds = (ns) => (Number(ns) / 1e9).toFixed(3);
  if (streamed.all.count > 0) {
    out.push(`  log time ${summary.start_ns} .. ${summary.end_ns} ns (${seconds(streamed.all.start)} .. ${seconds(streamed.all.end)} s)`);
  }
  if (streamed.decoded > 0) out.push(`  ${count(streamed.decoded, "CDR message")} decoded with @foxglove/omgidl-serialization`);
  for (const [t, c] of compare) out.push(`  ${count(c.lines.size, "message")} on ${t} match ${c.path}`);
  out.push(`  schema encodings: ${summary.schema_encodings.join(", ") || "(none)"}; message encodings: ${summary.message_encodings.join(", ") || "(none)"}`);
  out.push(`  CRCs checked: chunks${summary.data_section_crc ? ", data section" : ""}${summary.summary_crc ? ", summary" : ""}; Statistics ${summary.statistics ? "match" : "absent"}`);
  const width = Math.max(5, ...channels.map((c) => c.topic.length));
  for (const c of channels) {
    out.push(`  ${String(c.messages).padStart(8)}  ${c.topic.padEnd(width)}  ${c.message_encoding} / ${c.schema_encoding || "no schema"} ${c.schema_name}`.trimEnd());
  }
  process.stdout.write(out.join("\n") + "\n");
}

main().catch((e) => {
  process.stderr.write(`mcap-check: internal error: ${e.stack ?? e}\n`);
  process.exit(1);
});
