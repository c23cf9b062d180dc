// Bad clients against a running ffteleop-view (docs/view.md, "Tests"): every
// kind the view must survive, then proof that it still serves. Usage:
//   node bad_clients.mjs URL VIEW_PID
// Prints one "bad_clients ..." line of measurements; exits non-zero with the
// reason when the view stops serving, its memory grows past the bound, or a
// misbehaving client got anything but an error status back.
import net from "node:net";
import fs from "node:fs";
import crypto from "node:crypto";
import WebSocket from "ws";

const [url, pidText] = process.argv.slice(2);
const viewPid = Number(pidText);
if (!url || !(viewPid > 0)) {
  console.error("usage: node bad_clients.mjs URL VIEW_PID");
  process.exit(2);
}
const { hostname, port } = new URL(url);
const wsUrl = url.replace(/^http/, "ws");
const SUBPROTOCOL = "foxglove.websocket.v1";
// The view's memory may grow by at most this over the whole storm: a stuck
// client's queue is bounded (4 MiB by default), everything else is freed.
const RSS_GROWTH_LIMIT_KB = 64 * 1024;

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const fail = (reason) => {
  console.error(`bad_clients: FAILED: ${reason}`);
  process.exit(1);
};
function rssKb() {
  const status = fs.readFileSync(`/proc/${viewPid}/status`, "utf8");
  const match = /VmRSS:\s+(\d+) kB/.exec(status);
  if (!match) fail(`no VmRSS for pid ${viewPid}: the view is gone`);
  return Number(match[1]);
}
function withTimeout(promise, ms, what) {
  return Promise.race([
    promise,
    sleep(ms).then(() => {
      throw new Error(`${what}: no answer within ${ms} ms`);
    }),
  ]);
}

// A well-behaved client: connects, takes the advertise, subscribes to
// `topics` (all when empty), resolves with the number of message frames
// received within `ms`.
function goodClient(ms, topics = []) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(wsUrl, [SUBPROTOCOL]);
    let frames = 0;
    ws.on("message", (data, isBinary) => {
      if (isBinary) {
        frames += 1;
        return;
      }
      const message = JSON.parse(data.toString());
      if (message.op === "advertise") {
        let next = 1;
        const subscriptions = message.channels
          .filter((c) => topics.length === 0 || topics.includes(c.topic))
          .map((c) => ({ id: next++, channelId: c.id }));
        ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
        setTimeout(() => ws.close(), ms);
      }
    });
    ws.on("close", () => resolve(frames));
    ws.on("error", reject);
  });
}

// A client that sends `payloads` after the handshake and collects the
// status messages the view answers with.
function misbehavingClient(payloads) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(wsUrl, [SUBPROTOCOL]);
    const statuses = [];
    let closed = false;
    ws.on("open", async () => {
      for (const p of payloads) ws.send(p.data, { binary: p.binary ?? false });
      await sleep(300);
      ws.close();
    });
    ws.on("message", (data, isBinary) => {
      if (!isBinary) {
        const message = JSON.parse(data.toString());
        if (message.op === "status") statuses.push(message);
      }
    });
    ws.on("close", () => {
      if (!closed) resolve(statuses);
      closed = true;
    });
    ws.on("error", reject);
  });
}

// Raw TCP: bytes that are not HTTP, a handshake cut short, and an upgrade
// whose client then never reads another byte.
function rawSend(bytes, holdMs) {
  return new Promise((resolve) => {
    const socket = net.connect(Number(port), hostname, () => {
      socket.write(bytes);
      setTimeout(() => socket.destroy(), holdMs);
    });
    socket.on("data", () => {});
    socket.on("error", () => {});
    socket.on("close", resolve);
  });
}
function stuckClient() {
  // Handshake by hand, then subscribe to everything and pause reading: the
  // kernel buffers fill and the view's queue for this client hits its cap.
  const socket = net.connect(Number(port), hostname);
  const key = crypto.randomBytes(16).toString("base64");
  socket.write(
    `GET / HTTP/1.1\r\nHost: ${hostname}:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
      `Sec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: ${SUBPROTOCOL}\r\n\r\n`,
  );
  let buffered = Buffer.alloc(0);
  let subscribed = false;
  socket.on("data", (chunk) => {
    if (subscribed) return;
    buffered = Buffer.concat([buffered, chunk]);
    // The advertise is a text frame of under 64 KiB, unmasked from the
    // server: take the channel ids out of it.
    const text = buffered.toString("latin1");
    const at = text.indexOf('"op":"advertise"');
    if (at < 0) return;
    const end = text.indexOf("]}", at);
    if (end < 0) return;
    const ids = [...text.slice(at, end).matchAll(/"id":(\d+)/g)].map((m) => Number(m[1]));
    const subscriptions = ids.map((channelId, i) => ({ id: i + 1, channelId }));
    const payload = Buffer.from(JSON.stringify({ op: "subscribe", subscriptions }));
    const mask = crypto.randomBytes(4);
    const header =
      payload.length < 126
        ? Buffer.from([0x81, 0x80 | payload.length])
        : Buffer.from([0x81, 0x80 | 126, payload.length >> 8, payload.length & 0xff]);
    const masked = Buffer.from(payload.map((b, i) => b ^ mask[i % 4]));
    socket.write(Buffer.concat([header, mask, masked]));
    subscribed = true;
    socket.pause();  // never read again
  });
  socket.on("error", () => {});
  return socket;
}

const rssStart = rssKb();
const before = await withTimeout(goodClient(1000), 10000, "first client");
if (before === 0) fail("a well-behaved client received no message before the storm");

// A client that never reads, open for the whole storm (the view's queue for
// it fills and its messages are dropped: the shell wrapper checks the count).
const stuck = stuckClient();

// 1. Malformed and unknown requests: each answered with an error status.
const requests = [
  { data: "this is not json" },
  { data: "{" },
  { data: "[".repeat(10000) },
  { data: JSON.stringify({ op: "noSuchOperation" }) },
  { data: JSON.stringify({ op: "advertise", channels: [{ id: 1, topic: "/x", encoding: "json", schemaName: "x" }] }) },
  { data: JSON.stringify({ op: "setParameters", parameters: [{ name: "x", value: 1 }] }) },
  { data: JSON.stringify({ op: "callService", serviceId: 1, callId: 1, encoding: "json" }) },
  { data: JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 999999 }] }) },
  { data: JSON.stringify({ op: "subscribe", subscriptions: "all" }) },
  { data: JSON.stringify({ op: "unsubscribe", subscriptionIds: [424242] }) },
  { data: Buffer.from([0x01, 1, 0, 0, 0, 0x7b, 0x7d]), binary: true },
  { data: crypto.randomBytes(256), binary: true },
];
const statuses = await withTimeout(misbehavingClient(requests), 10000, "misbehaving client");
const errors = statuses.filter((s) => s.level === 2).length;
if (errors < requests.length - 1) {
  fail(`${requests.length} bad requests got only ${errors} error statuses: ${JSON.stringify(statuses)}`);
}
await rawSend(Buffer.from("\x16\x03\x01 this is TLS, or noise\r\n\r\n"), 200);
await rawSend(Buffer.from("GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\n"), 200);  // cut short
await rawSend(crypto.randomBytes(4096), 200);

// 2. 100 clients at once, all subscribed to the slave's state.
const hundred = await withTimeout(
  Promise.all(Array.from({ length: 100 }, () => goodClient(2000, ["/state", "/slave/state"]))),
  30000,
  "100 clients",
);
const starved = hundred.filter((n) => n === 0).length;
if (starved > 0) fail(`${starved} of 100 simultaneous clients received nothing`);

// 3. 1,000 clients connecting and leaving, ten at a time; every fourth leaves
// mid-handshake, every fourth right after subscribing.
let cycles = 0;
const cycle = (i) =>
  new Promise((resolve) => {
    const ws = new WebSocket(wsUrl, [SUBPROTOCOL]);
    ws.on("error", () => resolve());
    ws.on("close", () => resolve());
    if (i % 4 === 0) {
      setImmediate(() => ws.terminate());
      return;
    }
    ws.on("message", (data, isBinary) => {
      if (isBinary) return;
      const message = JSON.parse(data.toString());
      if (message.op !== "advertise") return;
      if (i % 4 === 1) {
        ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: message.channels[0].id }] }));
      }
      ws.terminate();
    });
  });
for (let i = 0; i < 1000; i += 10) {
  await withTimeout(
    Promise.all(Array.from({ length: 10 }, (_, k) => cycle(i + k))),
    10000,
    `connect/leave cycles ${i}..${i + 9}`,
  );
  cycles += 10;
}

const rssPeak = rssKb();
stuck.destroy();
await sleep(500);
const after = await withTimeout(goodClient(1000), 10000, "client after the storm");
if (after === 0) fail("the view stopped serving: a well-behaved client received nothing after the storm");
const rssEnd = rssKb();
if (rssPeak - rssStart > RSS_GROWTH_LIMIT_KB) {
  fail(`the view's RSS grew by ${rssPeak - rssStart} kB during the storm (limit ${RSS_GROWTH_LIMIT_KB} kB)`);
}
console.log(
  `bad_clients error_statuses=${errors}/${requests.length} hundred_min_frames=${Math.min(...hundred)} ` +
    `cycles=${cycles} frames_before=${before} frames_after=${after} ` +
    `rss_kb_start=${rssStart} rss_kb_peak=${rssPeak} rss_kb_end=${rssEnd}`,
);
process.exit(0);
