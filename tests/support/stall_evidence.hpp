// Evidence that a live test's 1 kHz loops stalled: what `stall_evidence` looks
// for in the recordings a failed live test keeps, and what decides whether the
// test is run once more (tests/support/rerun_on_stall.sh, docs/testing.md).
//
// A stall is a LOOP_OVERRUN event whose missed ticks span more than the
// threshold, or a gap of more than the threshold between consecutive loop
// records of one recording (slave steps, or commands the master sent: both
// loops record one per tick). Overlapping findings in one recording are one
// stall. Everything here is pure: it takes decoded records and returns stalls.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/edge/record/recording.hpp"

namespace ffteleop::testing {

inline constexpr std::int64_t kDefaultStallThresholdNs = 20'000'000;  // 20 ms

struct Stall {
  std::int64_t start_ns = 0;   // CLOCK_REALTIME when the loop stopped ticking
  std::int64_t end_ns = 0;     // and when it ran again
  std::int64_t length_ns = 0;  // the longest single finding (overrun or gap) in it
  std::string what;            // e.g. "LOOP_OVERRUN 31 ticks; no slave step for 32.0 ms"
};

// Stalls longer than `threshold_ns` in `recording`, in time order. A
// LOOP_OVERRUN's value is taken as missed periods of the header's loop period
// (1 ms if the header has none).
std::vector<Stall> find_stalls(const Recording& recording,
                               std::int64_t threshold_ns = kDefaultStallThresholdNs);

// A pause the test caused on purpose (SIGSTOP of a process, say): a stall of
// that process's recording overlapping it is the fault under test, not
// evidence of a slow machine. LiveFixture::note_injected_pause() writes them,
// one a line, to kInjectedPausesFile beside the recordings:
//   <recording file name> <from_ns> <to_ns> <what...>
struct InjectedPause {
  std::string recording;  // file name, no directory: "master.rec"
  std::int64_t from_ns = 0;
  std::int64_t to_ns = 0;
  std::string what;
};
inline constexpr std::string_view kInjectedPausesFile = "injected_pauses.txt";

// Parses kInjectedPausesFile's text; blank lines and lines starting with '#'
// are skipped. Throws std::invalid_argument naming the line for a bad one.
std::vector<InjectedPause> parse_injected_pauses(std::string_view text);
std::string format_injected_pause(const InjectedPause& pause);  // one line of that file

// Splits `stalls` of the recording file named `recording_file` into evidence
// (returned) and those overlapping one of `pauses` for that file (appended to
// `injected`, if given).
std::vector<Stall> drop_injected(const std::vector<Stall>& stalls, std::string_view recording_file,
                                 const std::vector<InjectedPause>& pauses,
                                 std::vector<Stall>* injected = nullptr);

// "slave pid 4242" (the header's role and pid; "unknown" for no role).
std::string process_name(const RecordingHeader& header);
// "2026-12-15 10:11:12.345 UTC"
std::string format_wall_time(std::int64_t realtime_ns);
// One line: "<file>: <process>: <wall time> (+<s> s into the recording):
// stall of <ms> ms (<what>)".
std::string format_stall(const std::string& file, const RecordingHeader& header,
                         const Stall& stall);

}  // namespace ffteleop::testing
