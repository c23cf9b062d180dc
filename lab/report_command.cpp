#include "lab/report_command.hpp"

#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/control/controller.hpp"
#include "common/record/recording_reader.hpp"
#include "lab/figures.hpp"
#include "lab/metrics_json.hpp"
#include "lab/recording_analysis.hpp"
#include "lab/trace_csv.hpp"

namespace ffteleop {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

std::string format(const std::optional<double>& v, double scale) {
  if (!v) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", *v * scale);
  return buf;
}

std::string delay_line(const char* name, const std::optional<DelayStats>& d) {
  if (!d) return {};
  char buf[160];
  if (d->count == 0) {
    std::snprintf(buf, sizeof buf, "  %-15s no samples\n", name);
  } else {
    std::snprintf(buf, sizeof buf,
                  "  %-15s n=%zu  mean %.3f  p50 %.3f  p90 %.3f  p99 %.3f  max %.3f ms\n", name,
                  d->count, d->mean_ms, d->p50_ms, d->p90_ms, d->p99_ms, d->max_ms);
  }
  return buf;
}

std::string side_line(const char* name, const std::optional<SideSummary>& s, bool slave) {
  if (!s) return {};
  std::uint64_t rejected = 0;
  for (const std::uint64_t n : s->rejected) rejected += n;
  const auto events = [&](EventKind k) { return s->events[static_cast<std::size_t>(k)]; };
  char buf[320];
  int n = std::snprintf(
      buf, sizeof buf,
      "  %-6s %llu records (%s%s), %llu received, %llu rejected, %llu deadline missed, %llu "
      "liveliness lost, %llu status changes, %llu dropped",
      name, static_cast<unsigned long long>(s->records),
      std::string(read_stop_name(s->stop)).c_str(), s->closed ? ", closed" : ", not closed",
      static_cast<unsigned long long>(s->samples_received),
      static_cast<unsigned long long>(rejected),
      static_cast<unsigned long long>(events(EventKind::kDeadlineMissed)),
      static_cast<unsigned long long>(events(EventKind::kLivelinessLost)),
      static_cast<unsigned long long>(events(EventKind::kStatusChanged)),
      static_cast<unsigned long long>(s->dropped));
  if (slave && n > 0 && static_cast<std::size_t>(n) < sizeof buf) {
    std::snprintf(buf + n, sizeof buf - n, ", safe hold %.3f s", s->safe_hold_s);
  }
  return std::string(buf) + "\n";
}

void print_summary(const RunAnalysis& a, const std::string& trace_path) {
  std::string text = a.controller.empty() ? "(no controller)" : a.controller;
  if (a.metrics) {
    const Metrics& m = *a.metrics;
    text += ": " + std::to_string(a.trace.size()) + " steps over " +
            format(a.trace.empty() ? std::nullopt : std::optional(a.trace.back().t_s), 1) +
            " s | rise " + format(m.rise_time_s, 1) + " s | overshoot " +
            format(m.puncture_overshoot_mps, 1e3) + " mm/s | impact " +
            format(m.impact_force_n, 1e3) + " mN | settle " + format(m.collision_settling_s, 1) +
            " s | TV " + format(std::optional(m.control_tv_n), 1e3) + " mN";
  } else {
    text += ": master recording only";
  }
  text += "\n";
  if (a.origin) text += "  t = 0: " + a.origin->source + "\n";
  text += delay_line("forward delay", a.forward_delay);
  text += delay_line("backward delay", a.backward_delay);
  text += delay_line("round trip", a.round_trip);
  text += side_line("slave", a.slave_side, true);
  text += side_line("master", a.master_side, false);
  if (!trace_path.empty()) text += "  trace: " + trace_path + "\n";
  std::cout << text;
}

void write_text_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

int run_report_command(int argc, char** argv) {
  std::vector<std::string> paths;
  std::string out_dir;
  bool json = false;
  bool plot = false;

  po::options_description options(
      "Usage: ffteleop report RECORDING... [options]\n\n"
      "Analyses the recordings of a live run (master and/or slave; several slaves of different\n"
      "controllers allowed). Writes into DIR: trace-<controller>.csv (the columns of `ffteleop\n"
      "sim --trace`), metrics.jsonl (one object per slave recording), delays.json (measured\n"
      "delays, rejected samples, events). t = 0 is the master's command seq 1. A recording cut\n"
      "short by a crash is read up to its last complete record, with a warning.\n\nOptions");
  options.add_options()("help,h", "show this help")(
      "out", po::value(&out_dir), "output directory (default: the first recording's directory)")(
      "json", po::bool_switch(&json), "print the metrics.jsonl lines instead of a summary")(
      "plot", po::bool_switch(&plot), "also draw the paper-style figures into DIR");
  po::options_description hidden;
  hidden.add_options()("recording", po::value(&paths));
  po::options_description all;
  all.add(options).add(hidden);
  po::positional_options_description positional;
  positional.add("recording", -1);

  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  po::notify(vm);
  if (paths.empty()) throw po::error("no recordings given (try 'ffteleop report --help')");

  std::vector<Recording> recordings;
  recordings.reserve(paths.size());
  for (const std::string& path : paths) recordings.push_back(read_recording(path));

  std::vector<RunAnalysis> runs;
  for (const RunRecordings& run : pair_runs(recordings)) runs.push_back(analyze_run(run));
  for (const RunAnalysis& a : runs) {
    for (const std::string& w : a.warnings) std::cerr << "ffteleop report: warning: " << w << "\n";
  }

  if (out_dir.empty()) {
    out_dir = fs::path(paths.front()).parent_path().string();
    if (out_dir.empty()) out_dir = ".";
  }
  fs::create_directories(out_dir);

  std::string metrics_lines;
  std::vector<LabeledTrace> traces;
  std::map<std::string, int> label_uses;
  const Scenario* plot_scenario = nullptr;
  std::vector<std::string> trace_paths(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunAnalysis& a = runs[i];
    if (!a.metrics) continue;
    // Two runs of one controller keep both traces: the second is trace-<name>-2.csv.
    const int use = ++label_uses[a.controller];
    const std::string label = use == 1 ? a.controller : a.controller + "-" + std::to_string(use);
    trace_paths[i] = (fs::path(out_dir) / ("trace-" + label + ".csv")).string();
    TraceCsvWriter trace(trace_paths[i]);
    for (const TraceRow& row : a.trace) trace.on_row(row);
    trace.close();
    metrics_lines +=
        metrics_to_json(*parse_controller_name(a.controller), a.scenario->name, *a.metrics) + "\n";
    if (!a.trace.empty()) {
      traces.push_back({label, trace_paths[i]});
      if (plot_scenario == nullptr) plot_scenario = &*a.scenario;
    }
  }
  write_text_file(fs::path(out_dir) / "metrics.jsonl", metrics_lines);
  write_text_file(fs::path(out_dir) / "delays.json", delays_to_json(runs));

  std::vector<std::string> figures;
  if (plot) {
    if (plot_scenario == nullptr) {
      throw std::runtime_error("--plot: no slave trajectory to plot");
    }
    figures = plot_figures(out_dir, traces, *plot_scenario, plot_scenario->name + " (live)");
  }

  if (json) {
    std::cout << metrics_lines;
    return 0;
  }
  for (std::size_t i = 0; i < runs.size(); ++i) print_summary(runs[i], trace_paths[i]);
  std::cout << "metrics: " << (fs::path(out_dir) / "metrics.jsonl").string() << "\n"
            << "delays: " << (fs::path(out_dir) / "delays.json").string() << "\n";
  for (const std::string& f : figures) std::cout << "figure: " << f << "\n";
  return 0;
}

}  // namespace ffteleop
