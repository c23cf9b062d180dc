// The report of a live run: for each controller, the live metrics (from the
// slave's recording, by the same metric code) next to the offline simulator's
// on the same scenario, the measured delays, safety events, and figures.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/core/scenario/scenario.hpp"
#include "lab/live/link_impairments.hpp"

namespace ffteleop {

struct LiveRun {
  std::string controller;  // registry name
  std::string slave_recording;
  std::string master_recording;
  std::string netem_stats;  // ffteleop-netem's --stats-json; empty without netem
};

struct LiveReport {
  std::string path;         // out_dir/report.md
  std::string html_path;    // out_dir/report.html (lab/report/html_report.hpp)
  std::string claim_table;  // offline and live side by side (markdown); empty unless A, B, C ran
};

// Writes out_dir/report.md and report.html (and traces, figures, metrics.jsonl).
// The offline runs use `link` (nullopt: the scenario's constant delays).
LiveReport write_live_report(const std::string& out_dir, const Scenario& scenario,
                             const std::optional<LinkImpairments>& link,
                             const std::vector<LiveRun>& runs, bool plot);

}  // namespace ffteleop
