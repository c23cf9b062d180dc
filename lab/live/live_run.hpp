// One live run on localhost: ffteleop-slave, ffteleop-netem (with an
// impairment) and ffteleop-master as child processes of a ProcessGroup, until
// the master has driven the whole scenario. Used by `ffteleop run` and
// `ffteleop sweep --live`.
#pragma once

#include <optional>
#include <string>

#include "common/core/control/controller.hpp"
#include "common/core/scenario/scenario.hpp"
#include "lab/live/link_impairments.hpp"
#include "lab/live/process_group.hpp"
#include "lab/report/live_report.hpp"

namespace ffteleop {

struct LiveSettings {
  int domain_id = 0;  // the master side; with netem the slave side is domain_id + 1
  bool rt = false;
  double extra_timeout_s = 60.0;        // beyond the master's duration
  std::optional<LinkImpairments> link;  // nullopt: master and slave direct
  std::string secure_dir;               // DDS Security for all three; empty: off
};

// Writes scenario.pbtxt, the recordings, netem.json and the logs into `dir`;
// slave.rec and master.rec already there (an earlier run into the same
// folder) are removed first.
// Throws std::runtime_error when a child fails (its last line and log named),
// the run overruns, or the group is interrupted (every child stopped first).
LiveRun run_live(const LiveSettings& settings, const Scenario& scenario,
                 const std::string& controller, const std::string& dir, ProcessGroup& group);

}  // namespace ffteleop
