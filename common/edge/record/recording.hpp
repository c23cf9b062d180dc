// Recordings of the live system (idl/recording.proto) as plain structs: what
// RecordingWriter takes from the control loops and RecordingReader gives back.
//
// Like common/edge/config, this directory is an edge (files, threads, clocks,
// protobuf); the structs here are plain so the core and the loops never see
// protobuf.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/core/control/controller.hpp"
#include "common/core/link/link_port.hpp"
#include "common/core/model/samples.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/sim/slave_system.hpp"

namespace ffteleop {

inline constexpr std::string_view kRecordingMagic = "ffteleop-recording";
inline constexpr std::uint32_t kRecordingFormatVersion = 1;

// Numbered as record.EventKind in idl/recording.proto. A kind this build does
// not know (from a newer writer) is kept as its number.
enum class EventKind : std::uint8_t {
  kStart = 1,
  kStop = 2,  // written by RecordingWriter::close(); value: entries dropped
  kDeadlineMissed = 3,
  kLivelinessLost = 4,
  kLivelinessRecovered = 5,
  kPeerMatched = 6,
  kPeerLost = 7,
  kStatusChanged = 8,  // value: the new SlaveStatus as a number
  kStaleCommand = 9,
  kLoopOverrun = 10,
  kSampleRejected = 11,
  kWriterDropped = 12,  // written by the writer; value: entries dropped since the last one
  kInfo = 13,
  // Written by the writer as its last record when a write failed (if the file
  // still took it); value: errno; detail: the reason. Nothing follows it.
  kWriterFailed = 14,
};
inline constexpr int kEventKindCount = 14;  // kStart..kWriterFailed

// "start", "deadline_missed", ... ("unknown" for a number this build lacks).
std::string_view event_kind_name(EventKind kind);

struct RecordingHeader {
  std::string role;           // "master" | "slave"
  std::string controller;     // its name in the controller registry, e.g. "tuning"
  std::string scenario_text;  // the effective scenario, as to_text() prints it
  std::string ffteleop_version;
  std::string host;
  std::int64_t pid = 0;
  std::int64_t start_realtime_ns = 0;
  std::int64_t loop_period_ns = 0;
  std::string command_line;       // argv joined by spaces
  std::vector<std::string> argv;  // argv itself (empty in recordings older than the field)
  // The controller's declared diagnostics (Controller::diagnostic_specs()),
  // the names of every SlaveStepEntry's values. A recording older than the
  // field reads as kLegacyDiagnosticNames (what every slave step stored then).
  std::vector<std::string> diagnostic_names;
  std::vector<std::string> diagnostic_units;
  // As read from the file; the writer always writes kRecordingFormatVersion.
  std::uint32_t format_version = kRecordingFormatVersion;
};

// A header with this process's ffteleop version, host name, pid and start
// stamp (now) filled in; the caller adds role, controller, scenario, period
// and command line.
RecordingHeader this_process_header();

// CLOCK_REALTIME in nanoseconds: the clock of every stamp in a recording.
std::int64_t realtime_now_ns();

struct SentCommandEntry {
  ForceCommand command;
  std::int64_t send_stamp_ns = 0;
};

struct ReceivedCommandEntry {
  ForceCommand command;
  std::int64_t source_stamp_ns = 0;     // DDS source timestamp (sender's clock)
  std::int64_t reception_stamp_ns = 0;  // receiver's CLOCK_REALTIME when taken
  bool accepted = true;
  RejectReason reject_reason = RejectReason::kNone;
};

struct SentStateEntry {
  SlaveState state;
};

struct ReceivedStateEntry {
  SlaveState state;
  std::int64_t source_stamp_ns = 0;
  std::int64_t reception_stamp_ns = 0;
  bool accepted = true;
  RejectReason reject_reason = RejectReason::kNone;
};

// The fixed diagnostics recordings stored before they were per controller:
// backstepping's s, z, α, p̂, |ŵε|, |ŵα| (zero for other controllers).
inline constexpr std::array<std::string_view, 6> kLegacyDiagnosticNames = {
    "s_mps", "z_n", "alpha_n", "p_hat", "w_eps_norm", "w_alpha_norm"};
inline constexpr std::array<std::string_view, 6> kLegacyDiagnosticUnits = {"m/s",  "N", "N",
                                                                           "1/kg", "",  ""};

// A step's diagnostic values, inline (the slave loop never allocates for them).
struct DiagnosticValues {
  std::array<double, kMaxDiagnostics> values{};
  std::size_t count = 0;
  bool legacy = false;  // read from the old fixed fields (kLegacyDiagnosticNames)

  std::span<const double> view() const { return {values.data(), count}; }
  // Keeps the first kMaxDiagnostics values.
  void assign(std::span<const double> v) {
    count = std::min(v.size(), values.size());
    for (std::size_t i = 0; i < count; ++i) values[i] = v[i];
  }
};

// One control step of the slave.
struct SlaveStepEntry {
  std::int64_t stamp_ns = 0;  // CLOCK_REALTIME at the step
  SlaveOutput out;
  ForceCommand applied;  // the command applied over the step, after the hold factor
  SlaveStatus status = SlaveStatus::kActive;
  double hold_factor = 1.0;      // scale applied to the command in safe hold, [0, 1]
  DiagnosticValues diagnostics;  // named by the header's diagnostic_names
  // CLOCK_MONOTONIC at the step (the supervisor's clock), 0: unknown.
  std::int64_t monotonic_ns = 0;
  // The slave's link port after the step (SlaveSite::port().energy()); all 0
  // without a passivity layer and in recordings older than the field.
  PortEnergy port_energy;
};

struct EventEntry {
  std::int64_t stamp_ns = 0;
  EventKind kind = EventKind::kInfo;
  double value = 0.0;
  std::string detail;
};

// Every record after the header.
using RecordBody = std::variant<SentCommandEntry, ReceivedCommandEntry, SentStateEntry,
                                ReceivedStateEntry, SlaveStepEntry, EventEntry>;

// How reading a recording ended.
enum class ReadStop : std::uint8_t {
  kNone,       // still reading
  kEndOfFile,  // after a complete record: the whole file was read
  kTruncated,  // the file ends inside a record (a crash mid-write)
  kCorrupt,    // bytes that are not a record: bad length, checksum or message
  kIoError,    // read(2) failed
};
std::string_view read_stop_name(ReadStop stop);  // "reading", "end_of_file", "truncated", ...

// A whole recording in memory, records grouped by kind in file order.
struct Recording {
  std::string path;
  RecordingHeader header;
  std::vector<SentCommandEntry> commands_sent;
  std::vector<ReceivedCommandEntry> commands_received;
  std::vector<SentStateEntry> states_sent;
  std::vector<ReceivedStateEntry> states_received;
  std::vector<SlaveStepEntry> slave_steps;
  std::vector<EventEntry> events;

  // Where and why reading stopped (see RecordingReader).
  ReadStop stop = ReadStop::kNone;
  std::string stop_detail;
  std::uint64_t stop_offset = 0;
  std::uint64_t records_read = 0;  // including the header

  void add(RecordBody body);
};

}  // namespace ffteleop
