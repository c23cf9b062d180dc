// Recordings (idl/recording.proto) into other tools' formats (docs/view.md
// "Export"): one MCAP file for Foxglove and the mcap tools, or CSV files.
//
// Channels, per recording: /<name>/header, /<name>/command_sent,
// /<name>/command_received, /<name>/state_sent, /<name>/state_received,
// /<name>/slave_step and /<name>/event, where <name> is the recording's role
// ("master", "slave") or, when several recordings share a role,
// "<role>-<file stem>" (the parent folder's name instead of the stem when the
// stems are the same too, the recording's position 1, 2, ... as the last
// resort). A master's stream channels are command_sent, state_received and
// event, a slave's command_received, state_sent, slave_step and event; they
// exist even when empty, and any other stream gets its channel at its first
// record.
//
// Messages: encoding "protobuf", the schema the record's own message of
// idl/recording.proto (ffteleop.record.CommandReceived, ...) as a
// FileDescriptorSet, the data that message serialized (no crc32c). Times
// (uint64 ns): log time = the recording host's own stamp of the record
// (reception_stamp_ns of a received sample, send_stamp_ns of a sent command,
// stamp_ns of a sent state, a slave step, an event; the header's
// start_realtime_ns); publish time = the sample's stamp_ns (the sender's
// clock), or the log time when that is not positive (MCAP's rule for an
// unknown publish time). A log time that is not positive is refused (see
// export_mcap). sequence = the channel's own counter from 0. The header is
// also a Metadata record "ffteleop.<name>.header".
//
// A recording cut short or damaged is exported up to its last good record and
// the reader's diagnosis is returned in ExportSummary::warnings: the caller
// must print them (ffteleop export prints them on stderr).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ffteleop {

struct ExportChannel {
  std::string name;  // MCAP: the topic; CSV: the file written
  std::uint64_t messages = 0;
};

struct ExportSummary {
  std::string output;                   // the MCAP file or the CSV folder
  std::vector<ExportChannel> channels;  // in the order they were created
  std::vector<std::string> warnings;    // one line each, naming the recording
  std::uint64_t bytes = 0;              // MCAP: the file's size
};

// Writes every record of `recordings` into one MCAP file (messages in log
// time order across the recordings, each recording's own records in file
// order). Throws std::runtime_error, naming the file, for a missing file, one
// that is not a recording, a record whose own stamp is not a positive
// CLOCK_REALTIME time (named by recording, stream and byte offset) and any
// write error; `mcap_path` is then untouched (written as mcap_path.tmp,
// renamed at the end).
ExportSummary export_mcap(const std::vector<std::string>& recordings, const std::string& mcap_path);

// Writes `dir`/<name>_<stream>.csv for every stream above (created if needed)
// and `dir`/<name>_header.csv (field,value rows): a header row, then one row
// per record in file order: log_time_ns (the raw signed stamp: no stamp is
// refused here), then one column per scalar field, nested fields joined with
// '.', diagnostic_values.<diagnostic name>, numbers in their shortest exact
// form, enums by name, booleans true/false. Throws like export_mcap for bad
// input and write errors; no file of a failed export is left behind (each is
// written as .tmp and renamed once all are complete).
ExportSummary export_csv(const std::vector<std::string>& recordings, const std::string& dir);

}  // namespace ffteleop
