// The report of a sweep folder: OUT/report.md (and report.html) with the
// exact command and experiment file, the stability boundaries, the summary
// figures (lab/scripts/plot_sweep.py) and the metrics of every point.
#pragma once

#include <string>
#include <vector>

#include "lab/sweep/experiment.hpp"

namespace ffteleop {

struct SweepReportInput {
  std::string dir;  // holds results.csv and experiment.pbtxt
  const Experiment* experiment = nullptr;
  std::string mode;          // "offline" or "live"
  std::string command_line;  // what produced the results
  bool plot = true;
};

struct SweepReport {
  std::string path;                  // DIR/report.md
  std::string html_path;             // DIR/report.html
  std::vector<std::string> figures;  // paths of the PNGs
  std::string boundaries;            // the stability-boundary tables (markdown)
};

// Also writes DIR/sweep.pbtxt (command, mode, version) for reports made later.
// Throws std::runtime_error when the plotter or a write fails.
SweepReport write_sweep_report(const SweepReportInput& input);

// `ffteleop report DIR` of a sweep folder: rereads DIR/experiment.pbtxt and
// DIR/sweep.pbtxt; throws ConfigError if they are missing or bad, or if DIR
// is a shard's (its report is the merge's, docs/cluster.md).
SweepReport rewrite_sweep_report(const std::string& dir, bool plot);

// DIR holds a sweep's results (DIR/sweep.pbtxt or a shard's DIR/shard.json exists).
bool is_sweep_dir(const std::string& dir);

}  // namespace ffteleop
