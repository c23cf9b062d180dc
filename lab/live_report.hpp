// The report of a live run: for each controller, the live metrics (from the
// slave's recording, by the same metric code) next to the offline simulator's
// on the same scenario, the measured delays, safety events, and figures.
#pragma once

#include <string>
#include <vector>

#include "common/control/controller.hpp"
#include "common/scenario/scenario.hpp"

namespace ffteleop {

struct LiveRun {
  ControllerKind controller = ControllerKind::kTuning;
  std::string slave_recording;
  std::string master_recording;
};

// Writes out_dir/report.md (and traces, figures, metrics.jsonl); returns its path.
std::string write_live_report(const std::string& out_dir, const Scenario& scenario,
                              const std::vector<LiveRun>& runs, bool plot);

}  // namespace ffteleop
