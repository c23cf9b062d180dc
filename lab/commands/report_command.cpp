#include "lab/commands/report_command.hpp"

#include <boost/program_options.hpp>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/core/control/controller.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "lab/analysis/metrics_json.hpp"
#include "lab/analysis/recording_analysis.hpp"
#include "lab/analysis/trace_csv.hpp"
#include "lab/report/figures.hpp"
#include "lab/report/html_report.hpp"
#include "lab/report/recording_report.hpp"
#include "lab/report/report.hpp"
#include "lab/report/sweep_report.hpp"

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

// A run's name in file names: its controller (the master's "" is "master"),
// "-2", "-3" ... for a controller's later runs; nothing a path would misread.
std::vector<std::string> run_labels(const std::vector<RunAnalysis>& runs) {
  std::vector<std::string> labels;
  std::map<std::string, int> uses;
  for (const RunAnalysis& a : runs) {
    std::string base = a.controller.empty() ? "master" : a.controller;
    for (char& ch : base) {
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' && ch != '-') {
        ch = '_';
      }
    }
    const int use = ++uses[base];
    labels.push_back(use == 1 ? base : base + "-" + std::to_string(use));
  }
  return labels;
}

struct ReportOptions {
  std::vector<std::string> paths;  // recordings
  std::string out_dir;
  bool json = false;
  bool plot = true;
  bool html = true;
  std::vector<std::string> command;  // "ffteleop", "report", the arguments
};

// nullopt after --help.
std::optional<ReportOptions> parse_options(int argc, char** argv) {
  ReportOptions o;
  bool plot_compat = false;
  bool no_plot = false;
  bool no_html = false;
  po::options_description options(
      "Usage: ffteleop report RECORDING... [options]\n"
      "       ffteleop report SWEEP_DIR [--no-plot]\n\n"
      "A sweep folder (made by `ffteleop sweep`): rewrites its report.md, report.html and\n"
      "figures from its results.csv, experiment.pbtxt and sweep.pbtxt.\n\n"
      "Analyses the recordings of a live run (master and/or slave; several slaves of different\n"
      "controllers allowed). Writes into DIR: report.md and report.html (metrics table, the\n"
      "paper's claims when direct, backstepping and tuning are all there, figures, measured\n"
      "delays with histograms, and the commands and scenarios that produced the recordings),\n"
      "trace-<run>.csv (the columns of `ffteleop sim --trace`), metrics.jsonl (one object per\n"
      "slave recording), delays.json (measured delays, rejected samples, events) and\n"
      "delays-<run>.csv (every delay sample). t = 0 is the master's command seq 1. A recording\n"
      "cut short by a crash is read up to its last complete record, with a warning.\n\nOptions");
  options.add_options()("help,h", "show this help")(
      "out", po::value(&o.out_dir), "output directory (default: the first recording's directory)")(
      "json", po::bool_switch(&o.json), "print the metrics.jsonl lines instead of a summary")(
      "no-plot", po::bool_switch(&no_plot),
      "skip the figures (paper-style and delay histograms; they need python3-matplotlib)")(
      "plot", po::bool_switch(&plot_compat),
      "accepted for compatibility and ignored: the figures are drawn by default")(
      "no-html", po::bool_switch(&no_html), "skip report.html (it needs python3-markdown)");
  po::options_description hidden;
  hidden.add_options()("recording", po::value(&o.paths));
  po::options_description all;
  all.add(options).add(hidden);
  po::positional_options_description positional;
  positional.add("recording", -1);

  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return std::nullopt;
  }
  po::notify(vm);
  if (o.paths.empty()) throw po::error("no recordings given (try 'ffteleop report --help')");
  if (plot_compat && no_plot) throw po::error("--plot and --no-plot exclude each other");
  o.plot = !no_plot;
  o.html = !no_html;
  o.command.push_back("ffteleop");
  for (int i = 0; i < argc; ++i) o.command.emplace_back(argv[i]);
  if (o.out_dir.empty()) {
    o.out_dir = fs::path(o.paths.front()).parent_path().string();
    if (o.out_dir.empty()) o.out_dir = ".";
  }
  return o;
}

// Recordings of live runs -> the report and its files in o.out_dir.
int report_recordings(const ReportOptions& o) {
  std::vector<Recording> recordings;
  recordings.reserve(o.paths.size());
  for (const std::string& path : o.paths) recordings.push_back(read_recording(path));

  std::vector<RunAnalysis> runs;
  for (const RunRecordings& run : pair_runs(recordings)) runs.push_back(analyze_run(run));
  for (const RunAnalysis& a : runs) {
    for (const std::string& w : a.warnings) std::cerr << "ffteleop report: warning: " << w << "\n";
  }
  const std::vector<std::string> labels = run_labels(runs);
  const fs::path dir = o.out_dir;
  fs::create_directories(dir);

  RecordingReportInput report;
  report.command_line = shell_join(o.command);
  report.working_directory = fs::current_path().string();
  report.recording_count = recordings.size();
  std::string metrics_lines;
  std::vector<LabeledTrace> traces;
  std::vector<LabeledDelays> delays;
  const Scenario* plot_scenario = nullptr;
  std::vector<std::string> trace_paths(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunAnalysis& a = runs[i];
    RecordingReportRun entry;
    entry.analysis = &a;
    entry.label = labels[i];
    entry.delays_csv = "delays-" + labels[i] + ".csv";
    write_text_file(
        dir / entry.delays_csv,
        delay_samples_csv(delay_samples(a.recordings.master, a.recordings.slave), a.origin));
    delays.push_back({labels[i], (dir / entry.delays_csv).string()});
    if (a.metrics) {
      entry.trace_csv = "trace-" + labels[i] + ".csv";
      trace_paths[i] = (dir / entry.trace_csv).string();
      TraceCsvWriter trace(trace_paths[i]);
      trace.set_diagnostic_names(a.diagnostic_names);
      for (const TraceRow& row : a.trace) trace.on_row(row);
      trace.close();
      metrics_lines += metrics_to_json(a.controller, a.scenario->name, *a.metrics) + "\n";
      if (!a.trace.empty()) {
        traces.push_back({labels[i], trace_paths[i]});
        if (plot_scenario == nullptr) plot_scenario = &*a.scenario;
      }
    }
    report.runs.push_back(entry);
  }
  write_text_file(dir / "metrics.jsonl", metrics_lines);
  write_text_file(dir / "delays.json", delays_to_json(runs));

  std::vector<std::string> figures;
  if (!o.plot) {
    report.figures_note = "not drawn (`--no-plot`)";
  } else {
    try {
      if (plot_scenario == nullptr) {
        report.figures_note = "no slave trajectory to plot";
      } else {
        figures =
            plot_figures(dir.string(), traces, *plot_scenario, plot_scenario->name + " (live)");
        for (const std::string& f : figures) {
          report.figures.push_back(fs::path(f).filename().string());
        }
      }
      const std::vector<std::string> histograms = plot_delay_histograms(
          dir.string(), delays, plot_scenario ? plot_scenario->name + " (live)" : "");
      for (RecordingReportRun& run : report.runs) {
        const std::string name = "delays-" + run.label + ".png";
        for (const std::string& h : histograms) {
          if (fs::path(h).filename() == name) run.delays_figure = name;
        }
      }
      figures.insert(figures.end(), histograms.begin(), histograms.end());
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string(e.what()) + " (--no-plot skips the figures)");
    }
  }
  write_text_file(dir / "report.md", recording_report_markdown(report));
  std::string html_path;
  if (o.html) {
    try {
      html_path = write_html_report((dir / "report.md").string());
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string(e.what()) + "; " + (dir / "report.md").string() +
                               " is written (--no-html skips the HTML)");
    }
  }

  if (o.json) {
    std::cout << metrics_lines;
    return 0;
  }
  for (std::size_t i = 0; i < runs.size(); ++i) print_summary(runs[i], trace_paths[i]);
  std::cout << "metrics: " << (dir / "metrics.jsonl").string() << "\n"
            << "delays: " << (dir / "delays.json").string() << "\n";
  for (const std::string& f : figures) std::cout << "figure: " << f << "\n";
  std::cout << "report: " << (dir / "report.md").string() << "\n";
  if (!html_path.empty()) std::cout << "html: " << html_path << "\n";
  return 0;
}

}  // namespace

int run_report_command(int argc, char** argv) {
  const std::optional<ReportOptions> options = parse_options(argc, argv);
  if (!options) return 0;  // --help
  if (options->paths.size() == 1 && is_sweep_dir(options->paths.front())) {
    if (options->json || !options->html) {
      throw po::error("a sweep folder takes only --no-plot (--out is the folder itself)");
    }
    const SweepReport report = rewrite_sweep_report(options->paths.front(), options->plot);
    for (const std::string& f : report.figures) std::cout << "figure: " << f << "\n";
    std::cout << "report: " << report.path << "\nreport: " << report.html_path << "\n";
    return 0;
  }
  return report_recordings(*options);
}

}  // namespace ffteleop
