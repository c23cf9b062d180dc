// Reads ffteleop recordings (idl/recording.proto: varint-length-delimited
// Record messages) with protobufjs, for the live client tests (docs/view.md,
// "Tests"). Independent of ffteleop-view's code: the types come from a
// FileDescriptorSet protoc made of idl/recording.proto.
import { readFileSync } from "node:fs";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";

export function loadRoot(descriptorSetPath) {
  return protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(readFileSync(descriptorSetPath)));
}

export const OBJECT_OPTIONS = { longs: String, enums: String, defaults: true };

// Every record of the file as a plain object (64-bit integers as strings,
// enums by name); a record cut short at the end (a killed writer) is left out.
export function readRecording(root, path) {
  const Record = root.lookupType("ffteleop.record.Record");
  const bytes = readFileSync(path);
  const reader = protobuf.Reader.create(bytes);
  const out = [];
  while (reader.pos < reader.len) {
    const start = reader.pos;
    let record;
    try {
      record = Record.decodeDelimited(reader);
    } catch (e) {
      if (start === 0) throw new Error(path + ": not a recording: " + e.message);
      break;  // the last record, incomplete
    }
    out.push(Record.toObject(record, OBJECT_OPTIONS));
  }
  if (!out.length || !out[0].header || out[0].header.magic !== "ffteleop-recording") {
    throw new Error(path + ": no ffteleop-recording header");
  }
  return out;
}

// The samples of one stream (state_sent, command_sent, command_received,
// state_received), each with its message under `sample` and the record.
export function samples(records, stream) {
  const key = stream.startsWith("state") ? "state" : "command";
  return records.filter((r) => r[stream]).map((r) => ({ sample: r[stream][key], record: r[stream] }));
}

// Index by "stream_id/seq".
export function bySeq(list) {
  const m = new Map();
  for (const s of list) m.set(s.sample.stream_id + "/" + s.sample.seq, s.sample);
  return m;
}
