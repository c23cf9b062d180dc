// The page's protobuf decoder (view/web/protobuf_decode.js) against protobufjs
// (docs/view.md, "Tests"): messages of idl/recording.proto encoded by
// protobufjs from the FileDescriptorSet protoc makes must decode to the same
// values, 64-bit integers, enums, nested and repeated fields included.
//
// Usage: node protobuf_decode_test.mjs DESCRIPTOR_SET
//   DESCRIPTOR_SET: protoc --include_imports --descriptor_set_out of idl/recording.proto
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";
import path from "node:path";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";

const require = createRequire(import.meta.url);
const here = path.dirname(fileURLToPath(import.meta.url));
const PD = require(path.join(here, "../../view/web/protobuf_decode.js"));

if (process.argv.length < 3) {
  console.error("usage: node protobuf_decode_test.mjs DESCRIPTOR_SET");
  process.exit(2);
}
const setBytes = readFileSync(process.argv[2]);
const root = protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(setBytes));
const registry = PD.parseDescriptorSet(setBytes);

let failures = 0, passed = 0;
function test(name, fn) {
  try {
    fn();
    passed++;
    console.log("ok   " + name);
  } catch (e) {
    failures++;
    console.log("FAIL " + name + "\n" + (e && e.stack ? e.stack : e));
  }
}

const LONG_FIELDS = new Set(["seq", "stamp_ns", "stream_id", "command_seq", "command_stamp_ns",
  "send_stamp_ns", "source_stamp_ns", "reception_stamp_ns", "pid", "start_realtime_ns",
  "loop_period_ns", "monotonic_ns"]);

// protobufjs's view of an encoded message, in the decoder's conventions:
// field names as in the .proto, enums by name, 64-bit integers as strings.
function reference(typeName, bytes) {
  const T = root.lookupType(typeName);
  return T.toObject(T.decode(bytes), { longs: String, enums: String, defaults: true, arrays: true });
}
function encode(typeName, obj) {
  const T = root.lookupType(typeName);
  const message = T.fromObject(obj);
  const err = T.verify(message);
  if (err) throw new Error(typeName + ": " + err);
  return T.encode(message).finish();
}
// The decoder's "auto" longs must be Numbers when safe, else BigInt, of the
// same value as the string form.
function checkAutoLongs(auto, asString, where = "") {
  for (const [k, v] of Object.entries(asString)) {
    const a = auto[k];
    if (v !== null && typeof v === "object" && !Array.isArray(v)) {
      checkAutoLongs(a, v, where + k + ".");
    } else if (LONG_FIELDS.has(k)) {
      const big = BigInt(v);
      const safe = big <= BigInt(Number.MAX_SAFE_INTEGER) && big >= BigInt(Number.MIN_SAFE_INTEGER);
      assert.equal(typeof a, safe ? "number" : "bigint", where + k + " = " + v);
      assert.equal(BigInt(a), big, where + k);
    }
  }
}
function roundTrip(typeName, obj) {
  const bytes = encode(typeName, obj);
  const expected = reference(typeName, bytes);
  const got = PD.decode(registry, typeName, bytes, { longs: "string" });
  assert.deepStrictEqual(got, expected);
  checkAutoLongs(PD.decode(registry, "." + typeName, bytes), got);
  const big = PD.decode(registry, typeName, bytes, { longs: "bigint" });
  for (const k of Object.keys(got)) if (LONG_FIELDS.has(k)) assert.equal(typeof big[k], "bigint", k);
  return got;
}

// A deterministic PRNG (mulberry32), so that a failure reproduces.
let seed = 0x5eed;
function rand() {
  seed = (seed + 0x6d2b79f5) | 0;
  let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
  t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
}
const SPECIAL = [0, -0, 1, -1, 1e-300, -1e300, 5e-324, Number.MAX_VALUE, Infinity, -Infinity, NaN, 0.1, 1 / 3];
function dbl() {
  return rand() < 0.2 ? SPECIAL[Math.floor(rand() * SPECIAL.length)] : (rand() - 0.5) * 10 ** Math.floor(rand() * 12 - 6);
}
function u64() {
  const kinds = [0n, 1n, 127n, 128n, 2n ** 32n - 1n, 2n ** 32n, 2n ** 53n - 1n, 2n ** 53n, 2n ** 63n, 2n ** 64n - 1n];
  if (rand() < 0.5) return kinds[Math.floor(rand() * kinds.length)].toString();
  return (BigInt(Math.floor(rand() * 2 ** 32)) * 2n ** 32n + BigInt(Math.floor(rand() * 2 ** 32))).toString();
}
function i64() {
  const kinds = [0n, -1n, 1n, -(2n ** 31n), 2n ** 31n, -(2n ** 53n) + 1n, -(2n ** 53n), -(2n ** 63n), 2n ** 63n - 1n,
    1765900000123456789n];
  if (rand() < 0.5) return kinds[Math.floor(rand() * kinds.length)].toString();
  return BigInt.asIntN(64, BigInt(u64())).toString();
}
function status() {
  return ["STATUS_ACTIVE", "STATUS_SAFE_HOLD", "STATUS_FAULT"][Math.floor(rand() * 3)];
}
function command() {
  return { seq: u64(), stamp_ns: i64(), force_n: dbl(), force_dot_nps: dbl(), force_ddot_nps2: dbl(),
    phase: rand() < 0.5 ? "PHASE_MOVE" : "PHASE_PUSH", stream_id: u64(), energy_in_j: dbl(), wave_sqrt_w: dbl() };
}
function state() {
  return { seq: u64(), stamp_ns: i64(), command_seq: u64(), command_stamp_ns: i64(), position_m: dbl(),
    velocity_mps: dbl(), acceleration_mps2: dbl(), measured_force_n: dbl(), control_force_n: dbl(),
    desired_force_n: dbl(), status: status(), stream_id: u64(), energy_in_j: dbl(), wave_sqrt_w: dbl() };
}

test("the descriptor set has every message and enum protobufjs finds", () => {
  const names = [];
  (function walk(ns, prefix) {
    for (const n of ns.nestedArray) {
      const full = prefix ? prefix + "." + n.name : n.name;
      if (n instanceof protobuf.Type || n instanceof protobuf.Enum) names.push(full);
      if (n.nestedArray) walk(n, full);
    }
  })(root, "");
  assert.ok(names.includes("ffteleop.record.SlaveState"));
  for (const n of names) {
    assert.ok(registry.messages.has(n) || registry.enums.has(n), n);
  }
  assert.equal(registry.messages.size + registry.enums.size, names.length);
  assert.equal(registry.enums.get("ffteleop.record.SlaveStatus").values.get(1), "STATUS_SAFE_HOLD");
});

test("ForceCommand: 500 random commands (64-bit edges, special doubles, both phases)", () => {
  for (let i = 0; i < 500; ++i) roundTrip("ffteleop.record.ForceCommand", command());
});

test("SlaveState: 500 random states (every status)", () => {
  const seen = new Set();
  for (let i = 0; i < 500; ++i) seen.add(roundTrip("ffteleop.record.SlaveState", state()).status);
  assert.equal(seen.size, 3);
});

test("a typical live SlaveState: stamps as BigInt, small seqs as Number, values exact", () => {
  const s = { seq: 12345, stamp_ns: "1765912345678901234", command_seq: 12300, command_stamp_ns: "1765912345578901234",
    position_m: 0.0123456789, velocity_mps: -0.25, measured_force_n: 3.5, control_force_n: -1.25e-3,
    desired_force_n: 2, status: "STATUS_SAFE_HOLD", stream_id: "18446744073709551615" };
  const got = PD.decode(registry, "ffteleop.record.SlaveState", encode("ffteleop.record.SlaveState", s));
  assert.equal(got.seq, 12345);
  assert.equal(got.stamp_ns, 1765912345678901234n);
  assert.equal(got.stream_id, 18446744073709551615n);
  assert.equal(got.position_m, 0.0123456789);
  assert.equal(got.status, "STATUS_SAFE_HOLD");
  assert.equal(got.acceleration_mps2, 0);
  assert.equal(PD.decode(registry, "ffteleop.record.SlaveState", encode("ffteleop.record.SlaveState", s),
    { enums: "number" }).status, 1);
});

test("an empty message decodes to proto3 defaults", () => {
  const got = roundTrip("ffteleop.record.SlaveState", {});
  assert.equal(got.status, "STATUS_ACTIVE");
  assert.equal(PD.decode(registry, "ffteleop.record.SlaveState", new Uint8Array(0)).seq, 0);
});

test("an enum number without a name stays a number", () => {
  const T = root.lookupType("ffteleop.record.SlaveState");
  const bytes = T.encode(T.fromObject({ status: 7 })).finish();
  assert.equal(PD.decode(registry, "ffteleop.record.SlaveState", bytes).status, 7);
});

test("Records: nested messages, oneof, packed repeated doubles, repeated strings, fixed32", () => {
  for (let i = 0; i < 100; ++i) {
    roundTrip("ffteleop.record.Record", { state_sent: { state: state() }, crc32c: Math.floor(rand() * 2 ** 32) });
    roundTrip("ffteleop.record.Record", { command_received: { command: command(), source_stamp_ns: i64(),
      reception_stamp_ns: i64(), accepted: rand() < 0.5, reject_reason: "REJECT_STALE_STAMP" } });
    const vals = Array.from({ length: Math.floor(rand() * 8) }, dbl);
    const rec = roundTrip("ffteleop.record.Record", { slave_step: { stamp_ns: i64(), position_m: dbl(),
      applied: command(), status: status(), diagnostic_values: vals, port_energy: { in_j: dbl(), correction: dbl() },
      monotonic_ns: i64() } });
    assert.equal(rec.slave_step.diagnostic_values.length, vals.length);
  }
  const h = roundTrip("ffteleop.record.Record", { header: { magic: "ffteleop-recording", format_version: 1,
    role: "slave", argv: ["ffteleop-slave", "--domain", "5", "ünïcode ✓"], pid: -3, diagnostic_names: [] } });
  assert.equal(h.header.argv[3], "ünïcode ✓");
});

test("unpacked repeated doubles (as proto2 writers send them) decode too", () => {
  // SlaveStep.diagnostic_values = 16, wire type 1 (tag 129: 0x81 0x01), twice.
  const c = new Uint8Array(20);
  c.set([0x81, 0x01]); new DataView(c.buffer).setFloat64(2, 1.5, true);
  c.set([0x81, 0x01], 10); new DataView(c.buffer).setFloat64(12, -2.25, true);
  assert.deepStrictEqual(PD.decode(registry, "ffteleop.record.SlaveStep", c).diagnostic_values, [1.5, -2.25]);
  assert.deepStrictEqual(reference("ffteleop.record.SlaveStep", c).diagnostic_values, [1.5, -2.25]);
});

test("unknown fields of every wire type are skipped", () => {
  const known = encode("ffteleop.record.ForceCommand", { seq: 42, force_n: 1.25 });
  // field 100 varint, 101 fixed64, 102 bytes, 103 fixed32, 104 group with a varint inside
  const unknown = [0xa0, 0x06, 0xff, 0xff, 0x03, 0xa9, 0x06, 1, 2, 3, 4, 5, 6, 7, 8, 0xb2, 0x06, 3, 9, 9, 9,
    0xbd, 0x06, 1, 2, 3, 4, 0xc3, 0x06, 0x08, 0x05, 0xc4, 0x06];
  const bytes = new Uint8Array([...unknown, ...known]);
  const got = PD.decode(registry, "ffteleop.record.ForceCommand", bytes);
  assert.equal(got.seq, 42);
  assert.equal(got.force_n, 1.25);
  assert.deepStrictEqual(PD.decode(registry, "ffteleop.record.ForceCommand", bytes, { longs: "string" }),
    reference("ffteleop.record.ForceCommand", bytes));
});

test("truncated and malformed input throws, never returns garbage", () => {
  const bytes = encode("ffteleop.record.SlaveState", state());
  let threw = 0;
  // A cut at a field boundary is a valid shorter message; anything else must
  // throw. (protobufjs 7 accepts a varint cut after its fourth byte, so the
  // decoder may throw where it does not, never the other way round.)
  for (let n = 1; n < bytes.length; ++n) {
    const cut = bytes.subarray(0, n);
    let protobufjsThrew = false;
    try { reference("ffteleop.record.SlaveState", cut); } catch { protobufjsThrew = true; }
    let mine = null;
    try { mine = PD.decode(registry, "ffteleop.record.SlaveState", cut, { longs: "string" }); } catch { mine = null; }
    if (protobufjsThrew) assert.equal(mine, null, "cut at " + n + " of " + bytes.length);
    if (mine !== null) assert.deepStrictEqual(mine, reference("ffteleop.record.SlaveState", cut));
    threw += mine === null;
  }
  assert.ok(threw > 0);
  assert.throws(() => PD.decode(registry, "ffteleop.record.SlaveState", new Uint8Array([0x0a, 0x05, 1])));
  assert.throws(() => PD.decode(registry, "ffteleop.record.SlaveState", new Uint8Array([0x0f])));  // wire type 7
  assert.throws(() => PD.decode(registry, "ffteleop.record.Nope", new Uint8Array(0)), /unknown message type/);
});

test("a sub-view of a larger buffer (as a WebSocket frame's payload) decodes", () => {
  const s = state();
  const bytes = encode("ffteleop.record.SlaveState", s);
  const frame = new Uint8Array(13 + bytes.length);
  frame.set(bytes, 13);
  assert.deepStrictEqual(PD.decode(registry, "ffteleop.record.SlaveState", new DataView(frame.buffer, 13), { longs: "string" }),
    reference("ffteleop.record.SlaveState", bytes));
  assert.deepStrictEqual(PD.fromBase64(Buffer.from(bytes).toString("base64")), new Uint8Array(bytes));
});

console.log(`protobuf_decode_test: ${passed} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
