#include "lab/report/live_report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "common/core/metrics/claims.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "ffteleop/version.hpp"
#include "lab/analysis/metrics_json.hpp"
#include "lab/analysis/recording_analysis.hpp"
#include "lab/analysis/trace_csv.hpp"
#include "lab/report/figures.hpp"
#include "lab/report/html_report.hpp"
#include "lab/report/report.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

namespace {

std::string fmt(const std::optional<double>& v, double scale) {
  if (!v || !std::isfinite(*v)) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", *v * scale);
  return buf;
}

std::string ratio(const std::optional<double>& live, const std::optional<double>& offline) {
  if (!live || !offline || *offline == 0.0) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", *live / *offline);
  return buf;
}

struct Row {
  const char* name;
  const char* unit;
  double scale;
  std::optional<double> (*get)(const Metrics&);
};

const Row kRows[] = {
    {"rise_time_s", "s", 1, [](const Metrics& m) { return m.rise_time_s; }},
    {"puncture_overshoot_mps", "mm/s", 1e3,
     [](const Metrics& m) { return m.puncture_overshoot_mps; }},
    {"impact_force_n", "mN", 1e3, [](const Metrics& m) { return m.impact_force_n; }},
    {"peak_contact_force_n", "mN", 1e3, [](const Metrics& m) { return m.peak_contact_force_n; }},
    {"collision_settling_s", "s", 1, [](const Metrics& m) { return m.collision_settling_s; }},
    {"collision_settling_20_s", "s", 1, [](const Metrics& m) { return m.collision_settling_20_s; }},
    {"control_tv_n", "mN", 1e3,
     [](const Metrics& m) { return std::optional<double>(m.control_tv_n); }},
    {"max_abs_fc_dot_nps", "mN/s", 1e3,
     [](const Metrics& m) { return std::optional<double>(m.max_abs_fc_dot_nps); }},
    {"final Fm", "mN", 1e3,
     [](const Metrics& m) { return std::optional<double>(m.final_measured_force_n); }},
    // Transparency (docs/passivity.md, "Transparency"); a slave's recording
    // alone has no master position, so the drift may be absent.
    {"force_error_rms_n", "mN", 1e3,
     [](const Metrics& m) { return std::optional<double>(m.force_error_rms_n); }},
    {"contact_force_error_rms_n", "mN", 1e3,
     [](const Metrics& m) { return m.contact_force_error_rms_n; }},
    {"max_abs_position_drift_m", "mm", 1e3,
     [](const Metrics& m) { return m.max_abs_position_drift_m; }},
    {"dissipated_energy_j", "µJ", 1e6,
     [](const Metrics& m) { return std::optional<double>(m.dissipated_energy_j); }},
};

std::string delay_row(const char* what, const std::optional<DelayStats>& d) {
  if (!d || d->count == 0) return std::string("| ") + what + " | 0 | — | — | — | — |\n";
  char buf[160];
  std::snprintf(buf, sizeof buf, "| %s | %zu | %.3f | %.3f | %.3f | %.3f |\n", what, d->count,
                d->p50_ms, d->p99_ms, d->max_ms, d->mean_ms);
  return buf;
}

// ffteleop-netem's own account (its --stats-json), quoted as it wrote it.
std::string netem_stats_markdown(const std::string& path) {
  std::ifstream in(path);
  std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!json.empty() && (json.back() == '\n' || json.back() == ' ')) json.pop_back();
  if (json.empty()) return "ffteleop-netem wrote no statistics (" + path + ").\n\n";
  return "ffteleop-netem's statistics (added delay in ms, release lateness in µs):\n\n```json\n" +
         json + "\n```\n\n";
}

}  // namespace

LiveReport write_live_report(const std::string& out_dir, const Scenario& scenario,
                             const std::optional<LinkImpairments>& link,
                             const std::vector<LiveRun>& runs, bool plot) {
  std::ostringstream md;
  md << "# ffteleop live run\n\n"
     << "`ffteleop-master`, " << (link ? "`ffteleop-netem` " : "")
     << "and `ffteleop-slave` ran as separate processes on "
     << "localhost over Fast DDS (ffteleop " << kVersion
     << "), one controller after another. Each live metric comes from the slave's recording by "
        "the same code as the offline simulator's; t = 0 is the master's first command.\n\n";
  if (link) {
    md << "Link: master and slave on separate DDS domains, every sample through "
          "`ffteleop-netem`: forward (commands) `"
       << link->forward.text << "`, backward (states) `" << link->backward.text
       << "`. The offline column runs the same specs through the same impairment engine "
          "(virtual time, seeded), so it sees the same kind of link, not the same draws.\n\n";
  } else {
    md << "Link: master and slave direct on one DDS domain, no added delay; the offline "
          "column has zero delay too.\n\n";
  }
  ControllerMetrics live_all, offline_all;
  std::vector<LabeledTrace> traces;
  std::ofstream jsonl(fs::path(out_dir) / "metrics.jsonl");
  for (const LiveRun& run : runs) {
    const std::string& name = run.controller;
    std::vector<Recording> recordings;
    recordings.push_back(read_recording(run.master_recording));
    recordings.push_back(read_recording(run.slave_recording));
    const RunAnalysis a = analyze_run({&recordings[0], &recordings[1]});
    for (const std::string& w : a.warnings)
      std::cerr << "ffteleop run: " << name << ": " << w << "\n";
    if (!a.metrics) throw std::runtime_error(name + ": the slave recording has no trajectory");
    const Metrics offline =
        Simulator(scenario, run.controller, offline_links(scenario, link)).run().metrics;
    live_all.put(run.controller, *a.metrics);
    offline_all.put(run.controller, offline);
    jsonl << metrics_to_json(run.controller, scenario.name + " (live)", *a.metrics) << "\n"
          << metrics_to_json(run.controller, scenario.name + " (offline)", offline) << "\n";

    const fs::path dir = fs::path(out_dir) / "live" / name;
    const std::string trace_path = (dir / "trace.csv").string();
    TraceCsvWriter trace(trace_path);
    trace.set_diagnostic_names(a.diagnostic_names);
    for (const TraceRow& row : a.trace) trace.on_row(row);
    trace.close();
    traces.push_back({name, trace_path});

    md << "## `" << name << "`\n\n| metric | unit | offline | live | live / offline |\n"
       << "|---|---|---|---|---|\n";
    for (const Row& r : kRows) {
      md << "| `" << r.name << "` | " << r.unit << " | " << fmt(r.get(offline), r.scale) << " | "
         << fmt(r.get(*a.metrics), r.scale) << " | " << ratio(r.get(*a.metrics), r.get(offline))
         << " |\n";
    }
    md << "\nMeasured delays (ms):\n\n| path | samples | p50 | p99 | max | mean |\n"
       << "|---|---|---|---|---|---|\n"
       << delay_row("master → slave (command)", a.forward_delay)
       << delay_row("slave → master (state)", a.backward_delay)
       << delay_row("round trip (echoed command stamp)", a.round_trip) << "\n";
    if (!run.netem_stats.empty()) md << netem_stats_markdown(run.netem_stats);
    if (a.slave_side) {
      const SideSummary& s = *a.slave_side;
      md << "Slave: " << s.samples_received << " commands received, rejected: ";
      for (int r = 1; r < kRejectReasonCount; ++r) {
        md << (r > 1 ? ", " : "") << reject_reason_name(static_cast<RejectReason>(r)) << " "
           << s.rejected[r];
      }
      md << "; SAFE_HOLD " << s.safe_hold_s << " s, FAULT " << s.fault_s
         << " s within the scenario; recording: " << s.records << " records, "
         << read_stop_name(s.stop) << ", " << s.dropped << " dropped.\n\n";
    }
  }
  LiveReport report;
  if (has_paper_roles(live_all)) {
    std::vector<ConfigurationResult> columns(2);
    columns[0].label = scenario.name + " offline";
    columns[0].metrics = offline_all;
    columns[1].label = scenario.name + " live";
    columns[1].metrics = live_all;
    report.claim_table = claim_table_markdown(columns);
    md << "## The paper's claims, offline and live\n\n" << report.claim_table << "\n";
  }
  if (plot && !traces.empty()) {
    const fs::path fig_dir = fs::path(out_dir) / "figures";
    fs::create_directories(fig_dir);
    md << "## Figures (live)\n\n";
    for (const std::string& f : plot_figures(fig_dir.string(), traces, scenario, "live")) {
      md << "![" << fs::path(f).filename().string() << "](figures/"
         << fs::path(f).filename().string() << ")\n\n";
    }
  }
  report.path = (fs::path(out_dir) / "report.md").string();
  std::ofstream out(report.path);
  out << md.str();
  out.close();
  if (!out) throw std::runtime_error(report.path + ": cannot write the report");
  report.html_path = write_html_report(report.path);
  return report;
}

}  // namespace ffteleop
