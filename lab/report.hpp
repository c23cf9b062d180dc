// The reproduction report (report.md): claim table, metrics and figures for
// each configuration, literal first, with every departure from it named.
#pragma once

#include <string>
#include <vector>

#include "common/metrics/claims.hpp"
#include "common/scenario/scenario.hpp"

namespace ffteleop {

struct ConfigurationResult {
  std::string label;                 // e.g. "paper" (literal), "paper-calibrated"
  std::string rationale;             // why this configuration exists
  std::vector<std::string> changes;  // "field: paper value -> this value"
  Scenario scenario;
  ControllerMetrics metrics;
  std::string figure_dir;            // relative to the report directory
  std::vector<std::string> figures;  // file names inside figure_dir
};

// The claim table in Markdown: one row per claim, one column per configuration.
std::string claim_table_markdown(const std::vector<ConfigurationResult>& configurations);

// Writes dir/report.md; throws std::runtime_error on I/O failure.
void write_report(const std::string& dir, const std::vector<ConfigurationResult>& configurations,
                  const std::string& command_line);

}  // namespace ffteleop
