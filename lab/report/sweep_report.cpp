#include "lab/report/sweep_report.hpp"

#include <google/protobuf/text_format.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/edge/config/scenario_io.hpp"
#include "ffteleop/version.hpp"
#include "idl/experiment.pb.h"
#include "lab/report/figures.hpp"
#include "lab/report/html_report.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRunFile = "sweep.pbtxt";
constexpr const char* kExperimentCopy = "experiment.pbtxt";
constexpr const char* kShardManifest = "shard.json";  // lab/sweep/sweep_merge.hpp

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

std::string values_summary(const SweepAxis& axis) {
  const std::size_t n = axis.values.size();
  if (n <= 8 || axis.is_text()) {
    std::string out;
    for (double v : axis.values) out += (out.empty() ? "" : ", ") + axis_value_text(axis, v);
    return out;
  }
  return format_axis_value(axis.values.front()) + ", " + format_axis_value(axis.values[1]) +
         ", … " + format_axis_value(axis.values.back()) + " (" + std::to_string(n) + " values)";
}

std::string points_section(const Experiment& e, std::size_t points) {
  std::string out = "## Points\n\n";
  out += std::to_string(points) + " points: every combination of the axes' values with each of ";
  for (std::size_t i = 0; i < e.controllers.size(); ++i) {
    out += (i == 0 ? "" : ", ") + std::string("`") + e.controllers[i] + "`";
  }
  out += ", on the preset `" + e.preset + "` with the file's changes.\n\n";
  for (const SweepAxis& axis : e.axes) {
    out += "- **" + axis.name + "**: " + values_summary(axis);
    if (!axis.targets.empty()) {
      out += "; sets ";
      for (std::size_t i = 0; i < axis.targets.size(); ++i) {
        const AxisTarget& t = axis.targets[i];
        out += (i == 0 ? "" : ", ") + std::string("`") + t.field + "`" +
               (t.scale == 1.0 ? "" : " = " + format_axis_value(t.scale) + " × value");
      }
    }
    out += "\n";
  }
  auto link = [](const std::optional<std::string>& spec, const char* field) {
    return spec ? "`" + *spec + "` (netem engine)"
                : std::string("the scenario's constant `") + field + "`";
  };
  out += "- forward (master → slave): " + link(e.forward, "link.forward_delay_s") + "\n";
  out += "- backward (slave → master): " + link(e.backward, "link.backward_delay_s") + "\n\n";
  out +=
      "Offline, each point runs in virtual time and is deterministic: the same point gives the "
      "same row on any machine and in any order (the netem engine's random draws are seeded by "
      "the spec's `seed`, else its fixed default, so every point sees the same draws).\n\n";
  return out;
}

config::SweepRun read_run_file(const std::string& dir) {
  config::SweepRun run;
  read_text_format_file((fs::path(dir) / kRunFile).string(), run);
  return run;
}

}  // namespace

bool is_sweep_dir(const std::string& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && (fs::exists(fs::path(dir) / kRunFile, ec) ||
                                       fs::exists(fs::path(dir) / kShardManifest, ec));
}

SweepReport write_sweep_report(const SweepReportInput& input) {
  const Experiment& e = *input.experiment;
  const fs::path dir(input.dir);
  const fs::path results = dir / "results.csv";

  config::SweepRun run;
  run.set_command(input.command_line);
  run.set_mode(input.mode);
  run.set_version(kVersion);
  run.set_name(e.name);
  std::string run_text;
  google::protobuf::TextFormat::PrintToString(run, &run_text);
  write_text(dir / kRunFile, run_text);

  SweepReport report;
  const fs::path figure_dir = dir / "figures";
  std::vector<std::string> argv = {"/usr/bin/python3",
                                   lab_script_path("plot_sweep.py"),
                                   "--results",
                                   results.string(),
                                   "--divergence-speed-mps",
                                   format_axis_value(e.divergence_speed_mps),
                                   "--out",
                                   figure_dir.string(),
                                   "--title",
                                   e.name + " (" + input.mode + ")"};
  for (const SweepAxis& axis : e.axes) argv.insert(argv.end(), {"--axis", axis.name});
  if (!input.plot) argv.push_back("--no-figures");
  const ProcessResult plotted = run_process(argv);
  if (plotted.exit_status != 0) {
    throw std::runtime_error("plot_sweep.py failed (exit " + std::to_string(plotted.exit_status) +
                             "); its message is above");
  }
  std::istringstream lines(plotted.stdout_text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) report.figures.push_back(line);
  }
  const std::string tables = read_text(figure_dir / "tables.md");
  const std::size_t metrics_at = tables.find("## Metrics of every point");
  report.boundaries = tables.substr(0, metrics_at);

  std::size_t points = 0;
  {
    std::ifstream csv(results);
    for (std::string line; std::getline(csv, line);) ++points;
    points = points > 0 ? points - 1 : 0;
  }

  std::string md = "# Sweep `" + e.name + "` (" + input.mode + ")\n\n";
  md += "Made by ffteleop " + std::string(kVersion) + " with\n\n```sh\n" + input.command_line +
        "\n```\n\nfrom this experiment file (a copy is `" + kExperimentCopy + "`):\n\n```\n" +
        read_text(dir / kExperimentCopy) + "\n```\n\n";
  md +=
      "Results: [`results.csv`](results.csv), [`results.jsonl`](results.jsonl), one row per "
      "point with every metric and every scenario parameter.\n\n";
  md += points_section(e, points);
  md += report.boundaries;
  if (!report.figures.empty()) {
    md += "## Figures\n\n";
    for (const std::string& f : report.figures) {
      const std::string name = fs::path(f).filename().string();
      md += "![" + fs::path(f).stem().string() + "](figures/" + name + ")\n\n";
    }
  } else {
    md += "## Figures\n\nNot drawn (`--no-plot`).\n\n";
  }
  if (metrics_at != std::string::npos) md += tables.substr(metrics_at);
  md +=
      "\n## Scenario before the axes\n\nThe preset with the file's changes, every field "
      "(`ffteleop sim --print-config` format); each point then sets its axes' fields.\n\n```\n" +
      to_text(e.scenario) + "```\n";
  report.path = (dir / "report.md").string();
  write_text(report.path, md);
  report.html_path = write_html_report(report.path);
  return report;
}

SweepReport rewrite_sweep_report(const std::string& dir, bool plot) {
  std::error_code ec;
  if (fs::exists(fs::path(dir) / kShardManifest, ec)) {
    // Its figures would show a part of each line (docs/cluster.md §2).
    throw ConfigError(dir + ": a shard of a sweep: its report is the merge's (`ffteleop sweep " +
                      "--merge OUT DIR...` of all its shards)");
  }
  const config::SweepRun run = read_run_file(dir);
  Experiment experiment = load_experiment((fs::path(dir) / kExperimentCopy).string());
  if (run.has_name()) experiment.name = run.name();  // the copy's file name is not the original's
  SweepReportInput input;
  input.dir = dir;
  input.experiment = &experiment;
  input.mode = run.mode();
  input.command_line = run.command();
  input.plot = plot;
  return write_sweep_report(input);
}

}  // namespace ffteleop
