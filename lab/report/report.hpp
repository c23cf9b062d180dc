// The reproduction report (report.md): claim table, metrics and figures for
// each configuration, literal first, with every departure from it named.
#pragma once

#include <string>
#include <vector>

#include "common/core/metrics/claims.hpp"
#include "common/core/scenario/scenario.hpp"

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

// One row of metrics_rows_markdown().
struct LabeledMetrics {
  std::string label;   // e.g. the run: "tuning", "tuning-2"
  std::string source;  // e.g. the slave recording's path
  Metrics metrics;
};

// The docs/model.md §8 metrics with their units: one row per entry, one column per
// metric (the rows of the per-configuration tables below).
std::string metrics_rows_markdown(const std::vector<LabeledMetrics>& rows);

// The fields whose value in `s` differs from `base`, as "path: base's value ->
// s's value" with the paths and values as to_text() prints them, in its
// order; the scenario's name is not a parameter and is left out.
std::vector<std::string> scenario_changes(const Scenario& s, const Scenario& base);

// argv as one line a POSIX shell splits back into the same words: words with
// anything but letters, digits and -_./=:,+@% are single-quoted.
std::string shell_join(const std::vector<std::string>& argv);

// "ffteleop <subcommand> <args>", shell-quoted, from a subcommand's argc/argv
// (argv[0] is the subcommand): what a report prints as its exact command.
std::string lab_command_line(int argc, char** argv);

// Writes dir/report.md; throws std::runtime_error on I/O failure.
void write_report(const std::string& dir, const std::vector<ConfigurationResult>& configurations,
                  const std::string& command_line);

}  // namespace ffteleop
