// report.md of `ffteleop report RECORDING...`: what the recordings of live
// runs measured (docs/model.md §8 metrics, the paper's claims when all three
// controllers are there, the link's delays) and what produced them (the
// report's own command line, each recording's header and scenario), with the
// figures the command drew. Pure: text from the analyses (lab/analysis/recording_analysis).
#pragma once

#include <string>
#include <vector>

#include "lab/analysis/recording_analysis.hpp"

namespace ffteleop {

struct RecordingReportRun {
  const RunAnalysis* analysis = nullptr;
  std::string label;      // "tuning", "tuning-2", "master": names the run's files
  std::string trace_csv;  // file names relative to the report's directory; empty: none
  std::string delays_csv;
  std::string delays_figure;  // empty when not drawn
};

struct RecordingReportInput {
  std::string command_line;       // the `ffteleop report ...` that wrote it, shell-quoted
  std::string working_directory;  // where it ran (relative paths in it are relative to this)
  std::size_t recording_count = 0;
  std::vector<RecordingReportRun> runs;
  std::vector<std::string> figures;  // the paper-style PNGs, relative to the report
  std::string figures_note;  // why there are none, or no delay histograms (e.g. "--no-plot")
};

std::string recording_report_markdown(const RecordingReportInput& input);

}  // namespace ffteleop
