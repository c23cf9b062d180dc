// Paper-style figures (Figs 3–6) from trace CSVs, drawn by lab/scripts/plot_figures.py
// with Debian's matplotlib: a real plotting library, not a hand-made one; and
// the lab's other scripts, run without a shell.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/core/scenario/scenario.hpp"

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

// A helper script of the lab (plot_figures.py, ...): installed next to the
// binary (<prefix>/share/ffteleop), else in the source tree.
std::string lab_script_path(const std::string& name);

// Histograms of the measured delays (forward, backward, round trip), one PNG
// per run, drawn by lab/scripts/plot_delays.py from CSVs written by
// delay_samples_csv() (lab/analysis/recording_analysis.hpp): out_dir/delays-<label>.png.
// Returns their paths; throws std::runtime_error with the plotter's message.
struct LabeledDelays {
  std::string label;  // file-name safe: letters, digits, '.', '_', '-'
  std::string csv_path;
};
std::vector<std::string> plot_delay_histograms(const std::string& out_dir,
                                               const std::vector<LabeledDelays>& runs,
                                               const std::string& title_suffix);

// Runs argv[0] with arguments, no shell; returns its exit status and stdout
// and, with capture_stderr, its stderr (otherwise it goes to ours).
struct ProcessResult {
  int exit_status = -1;
  std::string stdout_text;
  std::string stderr_text;
};
ProcessResult run_process(const std::vector<std::string>& argv, bool capture_stderr = false);

// The interpreter for the lab's scripts: $FFTELEOP_PYTHON, else /usr/bin/python3.
std::string python_interpreter();

}  // namespace ffteleop
