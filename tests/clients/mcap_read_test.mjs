// node mcap_read_test.mjs FILE.mcap EXPECTED.json [CSV_DIR]
//
// Reads an MCAP file written by `ffteleop export` with the official readers
// (@mcap/core: McapIndexedReader over a file handle, and McapStreamReader fed
// the bytes in pieces) and decodes every message with protobufjs types built
// from its channel's FileDescriptorSet schema (docs/view.md "Export", "Tests").
// EXPECTED.json (from count_records, independent of the export code):
//   {"/master/command_sent": {"count": N, "monotonic": true|false}, ...}
// Checks: per channel the message count (indexed reader, its statistics and
// the stream reader), sequences 0..N-1, every message decodes, log times never
// decrease on channels marked monotonic, the header metadata; with CSV_DIR,
// every CSV file's rows and cells equal the decoded messages (row k = sequence k).
// Prints one line per check group; exit 0 when all pass, 1 otherwise.
import { open, readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";

const [file, expectedPath, csvDir] = process.argv.slice(2);
if (!file || !expectedPath) {
  console.error("usage: node mcap_read_test.mjs FILE.mcap EXPECTED.json [CSV_DIR]");
  process.exit(2);
}
const expected = JSON.parse(await readFile(expectedPath, "utf8"));
let failures = 0;
const fail = (msg) => {
  failures += 1;
  if (failures <= 40) console.log(`FAIL: ${msg}`);
};

// ------------------------------------------------------------ indexed reader
const handle = await open(file, "r");
const size = BigInt((await handle.stat()).size);
const readable = {
  size: async () => size,
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    const { bytesRead } = await handle.read(buffer, 0, Number(length), Number(offset));
    if (bytesRead !== Number(length)) throw new Error(`short read at ${offset}`);
    return buffer;
  },
};
const reader = await McapIndexedReader.Initialize({ readable });

const types = new Map(); // schema id -> protobufjs Type
for (const [id, schema] of reader.schemasById) {
  if (schema.encoding !== "protobuf") fail(`schema ${schema.name}: encoding ${schema.encoding}`);
  const set = descriptor.FileDescriptorSet.decode(schema.data);
  const root = protobuf.Root.fromDescriptor(set);
  types.set(id, root.lookupType(schema.name));
}
const topicOf = new Map();
for (const [id, channel] of reader.channelsById) {
  topicOf.set(id, channel.topic);
  if (channel.messageEncoding !== "protobuf") fail(`${channel.topic}: ${channel.messageEncoding}`);
  if (!types.has(channel.schemaId)) fail(`${channel.topic}: no schema ${channel.schemaId}`);
}
const channelByTopic = new Map([...reader.channelsById].map(([id, c]) => [c.topic, id]));

// Every message, by channel, at its sequence.
const byChannel = new Map();
for (const id of reader.channelsById.keys()) byChannel.set(id, []);
let total = 0;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const type = types.get(reader.channelsById.get(m.channelId).schemaId);
  let decoded;
  try {
    decoded = type.decode(m.data);
  } catch (e) {
    fail(`${topicOf.get(m.channelId)} seq ${m.sequence}: does not decode: ${e.message}`);
    continue;
  }
  const list = byChannel.get(m.channelId);
  if (list[m.sequence] !== undefined) fail(`${topicOf.get(m.channelId)}: sequence ${m.sequence} twice`);
  list[m.sequence] = { logTime: m.logTime, publishTime: m.publishTime, decoded, type };
  total += 1;
}
const stats = reader.statistics;
if (!stats) fail("no Statistics record");
for (const [topic, want] of Object.entries(expected)) {
  const id = channelByTopic.get(topic);
  if (id === undefined) {
    fail(`${topic}: no channel`);
    continue;
  }
  const list = byChannel.get(id);
  if (list.length !== want.count) fail(`${topic}: ${list.length} messages, expected ${want.count}`);
  for (let k = 0; k < list.length; ++k) {
    if (list[k] === undefined) {
      fail(`${topic}: sequence ${k} missing`);
      break;
    }
  }
  if (stats && stats.channelMessageCounts.get(id) !== BigInt(want.count)) {
    fail(`${topic}: statistics say ${stats.channelMessageCounts.get(id)}, expected ${want.count}`);
  }
  if (want.monotonic) {
    for (let k = 1; k < list.length; ++k) {
      if (list[k] && list[k - 1] && list[k].logTime < list[k - 1].logTime) {
        fail(`${topic}: log time goes back at sequence ${k}`);
        break;
      }
    }
  }
  for (let k = 0; k < list.length; ++k) {
    if (list[k] && list[k].publishTime === 0n) {
      fail(`${topic}: publish time 0 at sequence ${k}`);
      break;
    }
  }
}
for (const [id, list] of byChannel) {
  if (list.length > 0 && !(topicOf.get(id) in expected)) {
    fail(`${topicOf.get(id)}: ${list.length} messages, none expected`);
  }
}
if (stats && stats.messageCount !== BigInt(total)) fail(`statistics: ${stats.messageCount} != ${total}`);
console.log(`indexed reader: ${reader.channelsById.size} channels, ${total} messages, ${reader.chunkIndexes.length} chunks`);

// Header metadata, one per recording, and the /<name>/header message.
const metadataNames = reader.metadataIndexes.map((m) => m.name);
for (const topic of Object.keys(expected).filter((t) => t.endsWith("/header"))) {
  const name = topic.split("/")[1];
  const records = [];
  for await (const m of reader.readMetadata({ name: `ffteleop.${name}.header` })) records.push(m);
  if (records.length !== 1) {
    fail(`metadata ffteleop.${name}.header: ${records.length} records (have ${metadataNames})`);
    continue;
  }
  const meta = records[0].metadata;
  const header = byChannel.get(channelByTopic.get(topic))?.[0]?.decoded;
  if (!header) continue;
  for (const key of ["role", "controller", "scenario_text", "host"]) {
    // Root.fromDescriptor keeps the .proto's field names (snake_case).
    if (meta.get(key) !== (header[key] ?? "")) {
      fail(`${topic}: metadata ${key} differs from the header message`);
    }
  }
  if (JSON.stringify(header.argv ?? []) !== meta.get("argv")) fail(`${topic}: metadata argv`);
  if (header.magic !== "ffteleop-recording") fail(`${topic}: magic ${header.magic}`);
}
console.log(`metadata: ${metadataNames.join(", ")}`);
await handle.close();

// ------------------------------------------------------------- stream reader
{
  const bytes = await readFile(file);
  const stream = new McapStreamReader({ validateCrcs: true });
  const counts = new Map();
  const ops = [];
  let footer = false;
  for (let at = 0; at < bytes.length; at += 65521) {
    stream.append(bytes.subarray(at, Math.min(bytes.length, at + 65521)));
    for (let r; (r = stream.nextRecord()); ) {
      if (ops[ops.length - 1] !== r.type) ops.push(r.type);
      if (r.type === "Message") counts.set(r.channelId, (counts.get(r.channelId) ?? 0) + 1);
      if (r.type === "Footer") footer = true;
    }
  }
  if (!stream.done()) fail("stream reader: not done at the end of the file");
  if (!footer) fail("stream reader: no Footer");
  if (ops[0] !== "Header") fail(`stream reader: first record ${ops[0]}`);
  for (const [topic, want] of Object.entries(expected)) {
    const got = counts.get(channelByTopic.get(topic)) ?? 0;
    if (got !== want.count) fail(`stream reader: ${topic}: ${got} messages, expected ${want.count}`);
  }
  const summaryAt = ops.indexOf("DataEnd");
  if (summaryAt < 0) fail("stream reader: no DataEnd");
  console.log(`stream reader: record kinds in order ${ops.slice(0, 8).join(" ")} ... ${ops.slice(summaryAt).join(" ")}`);
}

// ------------------------------------------------------------------- CSV
// RFC 4180 records (quoted cells may hold commas, quotes and newlines).
function parseCsv(text) {
  const rows = [];
  let row = [];
  let cell = "";
  let quoted = false;
  for (let i = 0; i < text.length; ++i) {
    const ch = text[i];
    if (quoted) {
      if (ch === '"' && text[i + 1] === '"') {
        cell += '"';
        ++i;
      } else if (ch === '"') {
        quoted = false;
      } else {
        cell += ch;
      }
    } else if (ch === '"') {
      quoted = true;
    } else if (ch === ",") {
      row.push(cell);
      cell = "";
    } else if (ch === "\n") {
      row.push(cell);
      rows.push(row);
      row = [];
      cell = "";
    } else {
      cell += ch;
    }
  }
  if (cell !== "" || row.length > 0) {
    row.push(cell);
    rows.push(row);
  }
  return rows;
}

// The CSV text of a decoded value (the export's rules: shortest round-trip
// numbers, enums by name, booleans true/false), compared as values.
function sameValue(cell, value) {
  if (typeof value === "number") {
    if (cell === "nan") return Number.isNaN(value);
    if (cell === "inf") return value === Infinity;
    if (cell === "-inf") return value === -Infinity;
    return cell !== "" && Number(cell) === value;
  }
  if (typeof value === "boolean") return cell === String(value);
  return cell === String(value);
}

if (csvDir) {
  let files = 0;
  let cells = 0;
  for (const [topic, want] of Object.entries(expected)) {
    const [name, streamName] = topic.slice(1).split("/");
    const path = `${csvDir}/${name}_${streamName}.csv`;
    let text;
    try {
      text = await readFile(path, "utf8");
    } catch (e) {
      fail(`${path}: ${e.message}`);
      continue;
    }
    files += 1;
    const rows = parseCsv(text);
    const list = byChannel.get(channelByTopic.get(topic)) ?? [];
    if (streamName === "header") {
      if (rows[0].join(",") !== "field,value") fail(`${path}: header row ${rows[0]}`);
      const fields = new Map(rows.slice(1).map((r) => [r[0], r[1]]));
      const h = list[0]?.decoded;
      if (h && fields.get("role") !== h.role) fail(`${path}: role ${fields.get("role")} != ${h.role}`);
      if (h && fields.get("scenario_text") !== h.scenario_text) fail(`${path}: scenario_text differs`);
      continue;
    }
    const head = rows[0];
    if (head[0] !== "log_time_ns") fail(`${path}: first column ${head[0]}`);
    if (rows.length - 1 !== want.count) fail(`${path}: ${rows.length - 1} rows, expected ${want.count}`);
    const type = list[0]?.type;
    if (!type) continue;
    // Every header name is a field path of the message (diagnostic_values.<name>: an element).
    const diagnosticColumns = head.filter((c) => c.startsWith("diagnostic_values."));
    const toObject = (t, m) => t.toObject(m, { defaults: true, longs: String, enums: String });
    // A column's value in a decoded message: the field path from the message's
    // type (an unset nested message reads as its defaults, as in the CSV).
    const columnValue = (object, column) => {
      if (column.startsWith("diagnostic_values.")) {
        return (object.diagnostic_values ?? [])[diagnosticColumns.indexOf(column)];
      }
      let t = type;
      let v = object;
      for (const part of column.split(".")) {
        const f = t?.fields[part];
        if (!f) return undefined;
        f.resolve();
        if (v === null || v === undefined) {
          v = toObject(t, t.create({}));
        }
        v = v[part];
        t = f.resolvedType instanceof protobuf.Type ? f.resolvedType : null;
      }
      if (v === null && t) return undefined; // a whole message is no CSV column
      return v;
    };
    const isField = (column) => {
      let t = type;
      for (const part of column.split(".")) {
        const f = t?.fields[part];
        if (!f) return false;
        f.resolve();
        t = f.resolvedType instanceof protobuf.Type ? f.resolvedType : null;
      }
      return t === null; // a scalar or an enum
    };
    for (const column of head.slice(1)) {
      if (!column.startsWith("diagnostic_values.") && !isField(column)) {
        fail(`${path}: column ${column} is no scalar field of ${type.fullName}`);
      }
    }
    for (let k = 0; k + 1 < rows.length && k < list.length; ++k) {
      const row = rows[k + 1];
      const m = list[k];
      if (row[0] !== String(m.logTime)) {
        fail(`${path} row ${k + 1}: log_time_ns ${row[0]} != MCAP log time ${m.logTime}`);
        break;
      }
      const object = toObject(type, m.decoded);
      let bad = false;
      for (let c = 1; c < head.length; ++c) {
        const v = columnValue(object, head[c]);
        if (v === undefined && row[c] === "") continue; // a missing diagnostic value
        ++cells;
        if (!sameValue(row[c], v)) {
          fail(`${path} row ${k + 1} ${head[c]}: CSV ${row[c]} != MCAP ${v}`);
          bad = true;
          break;
        }
      }
      if (bad) break;
    }
  }
  console.log(`csv: ${files} files, ${cells} cells equal to the decoded MCAP messages`);
}

if (failures > 0) {
  console.log(`${failures} failures`);
  process.exit(1);
}
console.log("mcap_read_test: all checks passed");
