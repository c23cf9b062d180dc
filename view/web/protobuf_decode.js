// A small, generic protobuf decoder driven by a serialized
// google.protobuf.FileDescriptorSet, as the Foxglove WebSocket protocol
// advertises it for every protobuf channel (docs/view.md, "Web page").
//
// The descriptor set itself is read with descriptor.proto's field numbers,
// which protobuf keeps stable. Decoded messages are plain objects keyed by the
// .proto field names (snake_case); singular scalar fields absent from the wire
// get proto3's default; enums are their value names (the number when unknown);
// 64-bit integers are Numbers when they are safe integers, else BigInts
// (option longs: "auto"), or always BigInt / String / Number.
//
// Usable from a page (global `ProtobufDecode`) and from node (`require`).
(function (root, factory) {
  const api = factory();
  if (typeof module === "object" && module && module.exports) {
    module.exports = api;
  } else {
    root.ProtobufDecode = api;
  }
})(typeof self !== "undefined" ? self : this, function () {
  "use strict";

  // FieldDescriptorProto.Type
  const T = {
    DOUBLE: 1, FLOAT: 2, INT64: 3, UINT64: 4, INT32: 5, FIXED64: 6, FIXED32: 7, BOOL: 8,
    STRING: 9, GROUP: 10, MESSAGE: 11, BYTES: 12, UINT32: 13, ENUM: 14, SFIXED32: 15,
    SFIXED64: 16, SINT32: 17, SINT64: 18,
  };
  const LABEL_REPEATED = 3;
  const TWO32 = 4294967296;
  const utf8 = new TextDecoder("utf-8");

  class Reader {
    constructor(bytes, start, end) {
      this.buf = bytes;
      this.pos = start || 0;
      this.end = end === undefined ? bytes.length : end;
      this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
      this.lo = 0;
      this.hi = 0;
    }
    done() {
      return this.pos >= this.end;
    }
    need(n) {
      if (this.pos + n > this.end) throw new Error("protobuf: truncated message at byte " + this.pos);
    }
    // A varint as two unsigned 32-bit halves, left in this.lo and this.hi
    // (no allocation per value).
    varint64() {
      let lo = 0, hi = 0, shift = 0, b;
      for (let i = 0; i < 10; ++i) {
        this.need(1);
        b = this.buf[this.pos++];
        if (i < 4) {
          lo = (lo | ((b & 0x7f) << shift)) >>> 0;
        } else if (i === 4) {
          lo = (lo | ((b & 0x0f) << 28)) >>> 0;
          hi = (b & 0x7f) >>> 4;
        } else {
          hi = (hi | ((b & 0x7f) << (3 + 7 * (i - 5)))) >>> 0;
        }
        shift += 7;
        if ((b & 0x80) === 0) {
          this.lo = lo;
          this.hi = hi;
          return;
        }
      }
      throw new Error("protobuf: varint longer than 10 bytes at byte " + this.pos);
    }
    // A varint known to fit 32 bits (tags, lengths, int32, enums): the low half.
    varint32() {
      const b0 = this.buf[this.pos];
      if (b0 < 0x80 && this.pos < this.end) {
        this.pos++;
        return b0;
      }
      this.varint64();
      return this.lo;
    }
    bytes() {
      const n = this.varint32();
      this.need(n);
      const out = this.buf.subarray(this.pos, this.pos + n);
      this.pos += n;
      return out;
    }
    skip(wireType, fieldNumber) {
      switch (wireType) {
        case 0: this.varint64(); break;
        case 1: this.need(8); this.pos += 8; break;
        case 2: { const n = this.varint32(); this.need(n); this.pos += n; break; }
        case 5: this.need(4); this.pos += 4; break;
        case 3: // start group: skip to the matching end group
          for (;;) {
            if (this.done()) throw new Error("protobuf: unterminated group " + fieldNumber);
            const tag = this.varint32();
            const wt = tag & 7;
            if (wt === 4) {
              if (tag >>> 3 !== fieldNumber) throw new Error("protobuf: mismatched end group");
              break;
            }
            this.skip(wt, tag >>> 3);
          }
          break;
        default: throw new Error("protobuf: bad wire type " + wireType + " at byte " + this.pos);
      }
    }
  }

  function u64Big(lo, hi) {
    return (BigInt(hi) << 32n) | BigInt(lo);
  }
  // 64-bit integer from halves, signed or not, in the requested representation.
  function makeLong(lo, hi, signed, longs) {
    if (longs === "auto" || longs === "number") {
      if (!signed || (hi & 0x80000000) === 0) {
        if (hi < 0x200000 || longs === "number") return hi * TWO32 + lo;
      } else {
        // negative: two's complement
        const nlo = (~lo + 1) >>> 0;
        const nhi = (~hi + (nlo === 0 ? 1 : 0)) >>> 0;
        if (nhi < 0x200000 || longs === "number") return -(nhi * TWO32 + nlo);
      }
    }
    let v = u64Big(lo, hi);
    if (signed) v = BigInt.asIntN(64, v);
    return longs === "string" ? v.toString() : v;
  }
  function zigzag64(lo, hi) {
    // (n >>> 1) ^ -(n & 1) on 64 bits
    const neg = lo & 1;
    let nlo = ((lo >>> 1) | (hi << 31)) >>> 0;
    let nhi = hi >>> 1;
    if (neg) {
      nlo = ~nlo >>> 0;
      nhi = ~nhi >>> 0;
    }
    return [nlo, nhi];
  }

  function wireTypeOf(type) {
    switch (type) {
      case T.DOUBLE: case T.FIXED64: case T.SFIXED64: return 1;
      case T.FLOAT: case T.FIXED32: case T.SFIXED32: return 5;
      case T.STRING: case T.BYTES: case T.MESSAGE: return 2;
      case T.GROUP: return 3;
      default: return 0;
    }
  }

  // --- descriptor.proto, read with its own field numbers ---------------------
  function parseEnum(bytes, fullPrefix, registry) {
    const r = new Reader(bytes);
    let name = "";
    const values = [];
    while (!r.done()) {
      const tag = r.varint32();
      const f = tag >>> 3, wt = tag & 7;
      if (f === 1 && wt === 2) name = utf8.decode(r.bytes());
      else if (f === 2 && wt === 2) {
        const vr = new Reader(r.bytes());
        let vname = "", vnum = 0;
        while (!vr.done()) {
          const t = vr.varint32();
          if (t >>> 3 === 1 && (t & 7) === 2) vname = utf8.decode(vr.bytes());
          else if (t >>> 3 === 2 && (t & 7) === 0) vnum = vr.varint32() | 0;
          else vr.skip(t & 7, t >>> 3);
        }
        values.push([vnum, vname]);
      } else r.skip(wt, f);
    }
    const full = fullPrefix ? fullPrefix + "." + name : name;
    const byNumber = new Map();
    for (const [num, vname] of values) if (!byNumber.has(num)) byNumber.set(num, vname);
    registry.enums.set(full, { name: full, values: byNumber });
  }

  function parseField(bytes) {
    const r = new Reader(bytes);
    const field = { name: "", number: 0, label: 1, type: 0, typeName: "", oneofIndex: -1, proto3Optional: false };
    while (!r.done()) {
      const tag = r.varint32();
      const f = tag >>> 3, wt = tag & 7;
      if (f === 1 && wt === 2) field.name = utf8.decode(r.bytes());
      else if (f === 3 && wt === 0) field.number = r.varint32();
      else if (f === 4 && wt === 0) field.label = r.varint32();
      else if (f === 5 && wt === 0) field.type = r.varint32();
      else if (f === 6 && wt === 2) field.typeName = utf8.decode(r.bytes()).replace(/^\./, "");
      else if (f === 9 && wt === 0) field.oneofIndex = r.varint32();
      else if (f === 17 && wt === 0) field.proto3Optional = r.varint32() !== 0;
      else r.skip(wt, f);
    }
    return field;
  }

  function parseMessage(bytes, fullPrefix, registry) {
    const r = new Reader(bytes);
    let name = "";
    const fields = [], nested = [], enums = [];
    while (!r.done()) {
      const tag = r.varint32();
      const f = tag >>> 3, wt = tag & 7;
      if (f === 1 && wt === 2) name = utf8.decode(r.bytes());
      else if (f === 2 && wt === 2) fields.push(parseField(r.bytes()));
      else if (f === 3 && wt === 2) nested.push(r.bytes());
      else if (f === 4 && wt === 2) enums.push(r.bytes());
      else r.skip(wt, f);
    }
    const full = fullPrefix ? fullPrefix + "." + name : name;
    const byNumber = new Map();
    for (const fd of fields) byNumber.set(fd.number, fd);
    registry.messages.set(full, { name: full, fields, byNumber });
    for (const n of nested) parseMessage(n, full, registry);
    for (const e of enums) parseEnum(e, full, registry);
  }

  function parseFile(bytes, registry) {
    const r = new Reader(bytes);
    let pkg = "", fileName = "";
    const messages = [], enums = [];
    while (!r.done()) {
      const tag = r.varint32();
      const f = tag >>> 3, wt = tag & 7;
      if (f === 1 && wt === 2) fileName = utf8.decode(r.bytes());
      else if (f === 2 && wt === 2) pkg = utf8.decode(r.bytes());
      else if (f === 4 && wt === 2) messages.push(r.bytes());
      else if (f === 5 && wt === 2) enums.push(r.bytes());
      else r.skip(wt, f);
    }
    registry.files.push(fileName);
    for (const m of messages) parseMessage(m, pkg, registry);
    for (const e of enums) parseEnum(e, pkg, registry);
  }

  function toBytes(data) {
    if (data instanceof Uint8Array) return data;
    if (data instanceof ArrayBuffer) return new Uint8Array(data);
    if (ArrayBuffer.isView(data)) return new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    throw new TypeError("protobuf: expected bytes");
  }

  // A registry of every message and enum type of a serialized FileDescriptorSet.
  function parseDescriptorSet(data) {
    const bytes = toBytes(data);
    const registry = { files: [], messages: new Map(), enums: new Map() };
    const r = new Reader(bytes);
    while (!r.done()) {
      const tag = r.varint32();
      if (tag >>> 3 === 1 && (tag & 7) === 2) parseFile(r.bytes(), registry);
      else r.skip(tag & 7, tag >>> 3);
    }
    return registry;
  }

  // --- messages --------------------------------------------------------------
  function defaultFor(field, registry, opts) {
    switch (field.type) {
      case T.STRING: return "";
      case T.BYTES: return new Uint8Array(0);
      case T.BOOL: return false;
      case T.MESSAGE: case T.GROUP: return null;
      case T.ENUM: return enumValue(field, 0, registry, opts);
      case T.INT64: case T.UINT64: case T.FIXED64: case T.SFIXED64: case T.SINT64:
        return opts.longs === "bigint" ? 0n : opts.longs === "string" ? "0" : 0;
      default: return 0;
    }
  }

  function enumValue(field, num, registry, opts) {
    if (opts.enums === "number") return num;
    const e = registry.enums.get(field.typeName);
    const name = e ? e.values.get(num) : undefined;
    return name === undefined ? num : name;
  }

  function readScalar(r, field, registry, opts) {
    const longs = opts.longs;
    switch (field.type) {
      case T.DOUBLE: { r.need(8); const v = r.view.getFloat64(r.pos, true); r.pos += 8; return v; }
      case T.FLOAT: { r.need(4); const v = r.view.getFloat32(r.pos, true); r.pos += 4; return v; }
      case T.FIXED32: { r.need(4); const v = r.view.getUint32(r.pos, true); r.pos += 4; return v; }
      case T.SFIXED32: { r.need(4); const v = r.view.getInt32(r.pos, true); r.pos += 4; return v; }
      case T.FIXED64: case T.SFIXED64: {
        r.need(8);
        const lo = r.view.getUint32(r.pos, true), hi = r.view.getUint32(r.pos + 4, true);
        r.pos += 8;
        return makeLong(lo, hi, field.type === T.SFIXED64, longs);
      }
      case T.INT64: r.varint64(); return makeLong(r.lo, r.hi, true, longs);
      case T.UINT64: r.varint64(); return makeLong(r.lo, r.hi, false, longs);
      case T.SINT64: { r.varint64(); const [lo, hi] = zigzag64(r.lo, r.hi); return makeLong(lo, hi, true, longs); }
      case T.INT32: return r.varint32() | 0;
      case T.UINT32: return r.varint32() >>> 0;
      case T.SINT32: { const n = r.varint32(); return (n >>> 1) ^ -(n & 1); }
      case T.BOOL: r.varint64(); return r.lo !== 0 || r.hi !== 0;
      case T.ENUM: return enumValue(field, r.varint32() | 0, registry, opts);
      case T.STRING: return utf8.decode(r.bytes());
      case T.BYTES: return r.bytes().slice();
      default: throw new Error("protobuf: field " + field.name + " has unsupported type " + field.type);
    }
  }

  function decodeWith(registry, type, r, end, opts, depth) {
    if (depth > 64) throw new Error("protobuf: nesting deeper than 64");
    const out = {};
    for (const field of type.fields) {
      if (field.label === LABEL_REPEATED) out[field.name] = [];
      else if (field.oneofIndex < 0 && !field.proto3Optional && opts.defaults) {
        out[field.name] = defaultFor(field, registry, opts);
      }
    }
    while (r.pos < end) {
      const tag = r.varint32();
      const num = tag >>> 3, wt = tag & 7;
      if (num === 0) throw new Error("protobuf: field number 0 at byte " + (r.pos - 1));
      const field = type.byNumber.get(num);
      if (!field) { r.skip(wt, num); continue; }
      const repeated = field.label === LABEL_REPEATED;
      if (field.type === T.MESSAGE) {
        if (wt !== 2) { r.skip(wt, num); continue; }
        const sub = registry.messages.get(field.typeName);
        if (!sub) throw new Error("protobuf: unknown message type " + field.typeName);
        const n = r.varint32();
        r.need(n);
        const subEnd = r.pos + n;
        const v = decodeWith(registry, sub, r, subEnd, opts, depth + 1);
        r.pos = subEnd;
        if (repeated) out[field.name].push(v);
        else out[field.name] = v;
        continue;
      }
      if (field.type === T.GROUP) { r.skip(wt, num); continue; }
      const expected = wireTypeOf(field.type);
      if (repeated && wt === 2 && expected !== 2) {
        // packed
        const n = r.varint32();
        r.need(n);
        const packEnd = r.pos + n;
        const saved = r.end;
        r.end = packEnd;
        while (r.pos < packEnd) out[field.name].push(readScalar(r, field, registry, opts));
        r.end = saved;
        continue;
      }
      if (wt !== expected) { r.skip(wt, num); continue; }
      const v = readScalar(r, field, registry, opts);
      if (repeated) out[field.name].push(v);
      else out[field.name] = v;
    }
    if (r.pos !== end) throw new Error("protobuf: field overruns its message");
    return out;
  }

  // Decodes `data` (Uint8Array / ArrayBuffer / DataView) as the message type
  // `typeName` (fully qualified, with or without the leading dot).
  // opts: { longs: "auto" | "bigint" | "string" | "number", enums: "name" | "number",
  //         defaults: true }
  function decode(registry, typeName, data, options) {
    const opts = Object.assign({ longs: "auto", enums: "name", defaults: true }, options || {});
    const type = registry.messages.get(String(typeName).replace(/^\./, ""));
    if (!type) throw new Error("protobuf: unknown message type " + typeName);
    const bytes = toBytes(data);
    const r = new Reader(bytes);
    return decodeWith(registry, type, r, bytes.length, opts, 0);
  }

  // A decoder bound to one type: decoder(bytes) -> object.
  function decoderFor(registry, typeName, options) {
    return (data) => decode(registry, typeName, data, options);
  }

  // base64 (as the advertise message carries schemas) -> Uint8Array.
  function fromBase64(text) {
    if (typeof atob === "function") {
      const s = atob(text);
      const out = new Uint8Array(s.length);
      for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
      return out;
    }
    return new Uint8Array(Buffer.from(text, "base64"));
  }

  return { parseDescriptorSet, decode, decoderFor, fromBase64, FieldType: T };
});
