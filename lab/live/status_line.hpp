// The status line of a live run (`ffteleop run`, `ffteleop sweep --live` on a
// terminal; docs/view.md "Status line"), e.g.
//   tuning  12.0/60.0 s  ACTIVE  Fm 1.23 N  rtt 201.3 ms  netem drops 0/0
// Pure formatting of a snapshot, tested without DDS or a clock; the watcher
// that fills the snapshot is lab/live/run_status.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/core/model/samples.hpp"

namespace ffteleop {

struct StatusSnapshot {
  std::string label;  // the controller (a sweep: the point's key)
  double elapsed_s = 0.0;
  double duration_s = 0.0;  // the scenario's
  // False: no DDS watcher (e.g. no view identity under --secure): elapsed time only.
  bool watching = true;
  // The latest slave state on the master side; nullopt: none yet.
  std::optional<SlaveStatus> slave_status;
  double measured_force_n = 0.0;
  std::optional<double> round_trip_ms;  // reception - command_stamp_ns; nullopt before a command
  double state_age_s = 0.0;             // since the latest state arrived
  // netem's drops per direction (forward/backward) from ffteleop/netem_stats;
  // shown when `netem`; nullopt: no statistics yet ("-").
  bool netem = false;
  std::optional<std::uint64_t> netem_forward_drops;
  std::optional<std::uint64_t> netem_backward_drops;
};

// One line, no newline and no control characters. A state older than 1.5 s
// says so ("state 3.2 s old"): the slave side went quiet.
std::string format_status_line(const StatusSnapshot& s);

}  // namespace ffteleop
