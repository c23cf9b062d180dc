// A minimal Foxglove WebSocket client for view_live_smoke_test.sh (docs/view.md,
// "Tests"): connects with subprotocol foxglove.websocket.v1, checks the
// serverInfo and the advertised channels, subscribes to CHANNELS for
// SECONDS, and checks each message frame: its subscription id, its log time
// equal to the sample's stamp_ns (field 2 of ForceCommand and SlaveState,
// 1 of LinkDelay, 3 of NetemStats, decoded here by hand), and a stamp within
// 10 s of now. Prints one JSON line: counts, and /link's median delays.
// The thorough clients (the official @foxglove/ws-protocol one, a browser)
// are other tests'.
// Usage: node view_smoke_client.mjs ws://HOST:PORT SECONDS TOPIC...
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";
import path from "node:path";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "..", "clients", "package.json"));
const WebSocket = require("ws");

const [url, secondsText, ...wanted] = process.argv.slice(2);
const seconds = Number(secondsText);
const fail = (why) => {
  console.error(`FAIL ${why}`);
  process.exit(1);
};

// The stamp_ns field's number in each channel's message.
const stampField = (topic) => (topic === "/link" ? 1 : topic === "/netem/stats" ? 3 : 2);

// The scalar fields of a protobuf message: field number -> BigInt (varint)
// or Number (a 64-bit field read as a double). Later occurrences win.
function fields(bytes) {
  const out = new Map();
  let i = 0;
  const varint = () => {
    let v = 0n, shift = 0n;
    for (;;) {
      if (i >= bytes.length) throw new Error("truncated varint");
      const b = bytes[i++];
      v |= BigInt(b & 0x7f) << shift;
      if ((b & 0x80) === 0) return v;
      shift += 7n;
    }
  };
  while (i < bytes.length) {
    const tag = Number(varint());
    const field = tag >> 3, type = tag & 7;
    if (type === 0) out.set(field, BigInt.asIntN(64, varint()));
    else if (type === 1) {
      out.set(field, Buffer.from(bytes.subarray(i, i + 8)).readDoubleLE(0));
      i += 8;
    } else if (type === 5) i += 4;
    else if (type === 2) {
      const n = Number(varint()); // not `i += varint()`: that adds to i as it was before
      i += n;
    }
    else throw new Error(`wire type ${type}`);
  }
  return out;
}

const median = (xs) => {
  if (xs.length === 0) return null;
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
};
// /link: one-way delays per direction (LinkDelay field 2 = 1 forward, 2
// backward; field 7 one_way_delay_s) and the states' round trips (field 8).
const delays = { forward: [], backward: [], round_trip: [] };

const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
ws.binaryType = "nodebuffer";
const channels = new Map(); // topic -> channel
const subscriptions = new Map(); // subscription id -> topic
const counts = {};
let serverInfo = null;
let subscribed = false;
const timer = setTimeout(() => fail(`no advertise of ${wanted.join(" ")} within 10 s`), 10000);

ws.on("open", () => {
  if (ws.protocol !== "foxglove.websocket.v1") fail(`subprotocol '${ws.protocol}'`);
});
ws.on("error", (e) => fail(`websocket: ${e.message}`));
ws.on("message", (data, isBinary) => {
  if (!isBinary) {
    const m = JSON.parse(data.toString());
    if (m.op === "serverInfo") serverInfo = m;
    if (m.op === "advertise") for (const c of m.channels) channels.set(c.topic, c);
    if (!subscribed && wanted.every((t) => channels.has(t))) {
      if (!serverInfo) fail("advertise before serverInfo");
      subscribed = true;
      clearTimeout(timer);
      const subs = wanted.map((t, k) => {
        subscriptions.set(k + 1, t);
        counts[t] = 0;
        return { id: k + 1, channelId: channels.get(t).id };
      });
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
      setTimeout(finish, seconds * 1000);
    }
    return;
  }
  if (data[0] !== 0x01) return; // not a message frame
  const sub = data.readUInt32LE(1);
  const logTime = data.readBigUInt64LE(5);
  const topic = subscriptions.get(sub);
  if (topic === undefined) fail(`a message for subscription ${sub}, never made`);
  let f;
  try {
    f = fields(data.subarray(13));
  } catch (e) {
    fail(`${topic}: ${e.message} in ${data.subarray(13).toString("hex")}`);
  }
  const stamp = f.has(stampField(topic)) ? f.get(stampField(topic)) : null;
  if (stamp === null || BigInt.asUintN(64, stamp) !== logTime) {
    fail(`${topic}: log time ${logTime} is not the sample's stamp_ns ${stamp}`);
  }
  const ageS = Math.abs(Date.now() / 1000 - Number(logTime) / 1e9);
  if (ageS > 10) fail(`${topic}: stamp ${logTime} is ${ageS} s from now`);
  counts[topic] += 1;
  if (topic === "/link") {
    const direction = f.get(2);
    if (direction === 1n) delays.forward.push(f.get(7) ?? 0);
    if (direction === 2n) delays.backward.push(f.get(7) ?? 0);
    if (f.has(8)) delays.round_trip.push(f.get(8));
  }
});

function finish() {
  ws.close();
  const topics = [...channels.keys()].sort();
  const c = [...channels.values()];
  console.log(JSON.stringify({
    server: serverInfo.name,
    topics,
    schemas: Object.fromEntries(c.map((x) => [x.topic, x.schemaName])),
    encodings: [...new Set(c.map((x) => `${x.encoding}/${x.schemaEncoding}`))],
    counts,
    link_median_s: Object.fromEntries(Object.entries(delays).map(([k, v]) => [k, median(v)])),
  }));
  process.exit(0);
}
