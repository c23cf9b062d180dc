// Recorded per-sample delays and losses, replayed by "trace FILE".
//
// The file is CSV:
//   # comments and blank lines are skipped
//   delay_ms,lost            <- header: a delay column (delay_ms, delay_us or
//   100.0,0                     delay_ns) and optionally `lost`; other columns
//   103.5,0                     (seq, stamps...) are allowed and ignored
//   ,1                       <- a lost sample's delay may be left empty
// `lost` is 0 or 1 (or false/true); a missing `lost` column means nothing is
// lost. Delays are decimal numbers >= 0. Row i gives the delay and fate of
// the i-th sample sent while the spec is active; after the last row the trace
// starts again from the first.
//
// Errors are TraceError, naming the file and line:
//   netem trace t.csv:3: delay_ms = abc: expected a number
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "netem/engine/impairment_spec.hpp"
#include "netem/engine/schedule.hpp"

namespace ffteleop::netem {

struct TraceSample {
  std::int64_t delay_ns = 0;
  bool lost = false;
  bool operator==(const TraceSample&) const = default;
};

struct Trace {
  std::string name;  // the file it came from, for messages
  std::vector<TraceSample> samples;
};

class TraceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Pure: reads CSV text; `name` is what messages call it.
Trace parse_trace(std::string_view csv, const std::string& name);

// The largest trace file load_trace() reads (about a million rows): a trace is
// held in memory, locked there under --rt.
inline constexpr std::size_t kMaxTraceBytes = std::size_t{16} << 20;

// Reads the file at `path`: a regular file of at most kMaxTraceBytes (a FIFO
// or a device is refused at once, never waited on or read whole).
Trace load_trace(const std::string& path);

// Loads every trace the spec or schedule names and has not loaded yet (each
// file once), so that the engine can be built from it.
void load_traces(ImpairmentSpec& spec);
void load_traces(Schedule& schedule);

}  // namespace ffteleop::netem
