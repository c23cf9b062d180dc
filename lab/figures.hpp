// Paper-style figures (Figs 3–6) from trace CSVs, drawn by lab/plot_figures.py
// with Debian's matplotlib: a real plotting library, not a hand-made one.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/scenario/scenario.hpp"

namespace ffteleop {

struct LabeledTrace {
  std::string label;  // controller name
  std::string path;
};

// Writes the PNGs into out_dir and returns their paths; throws
// std::runtime_error with the plotter's message when it fails.
std::vector<std::string> plot_figures(const std::string& out_dir,
                                      const std::vector<LabeledTrace>& traces,
                                      const Scenario& scenario, const std::string& title_suffix);

// Runs argv[0] with arguments, no shell; returns its exit status and stdout.
struct ProcessResult {
  int exit_status = -1;
  std::string stdout_text;
};
ProcessResult run_process(const std::vector<std::string>& argv);

}  // namespace ffteleop
