// What `ffteleop tune` leaves in OUT (docs/tuning.md §7): report.md,
// convergence.csv and figures/convergence.png (lab/scripts/plot_tune.py),
// tune.json, best.pbtxt (or best-<controller>.pbtxt) and, with two
// objectives, pareto.csv.
#pragma once

#include <string>
#include <vector>

#include "lab/tune/tune_run.hpp"

namespace ffteleop {

struct TuneReportInput {
  std::string dir;
  std::string command_line;
  bool plot = true;
  const TuneExperiment* tune = nullptr;
  const std::vector<TuneTrial>* trials = nullptr;       // the search's, in order
  const TuneTrial* best = nullptr;                      // nullptr: nothing feasible
  const std::vector<TuneTrial>* sensitivity = nullptr;  // of sensitivity_points(best)
  const tune::SearchSummary* summary = nullptr;
  std::size_t runs = 0, reused = 0, cached = 0;
  double elapsed_s = 0.0;
};

struct TuneReport {
  std::string path;                // report.md
  std::vector<std::string> files;  // every other file written
};

TuneReport write_tune_report(const TuneReportInput& input);

// The best configuration of `controller` as a scenario file (to_text, with a
// comment saying how to run it).
std::string best_scenario_text(const TuneExperiment& t, const std::string& controller,
                               const std::vector<double>& values);

// Whether every parameter applies to every controller (then one best.pbtxt).
bool one_best_file(const TuneExperiment& t);

}  // namespace ffteleop
