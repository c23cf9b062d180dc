#include "lab/report/recording_report.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <map>
#include <sstream>
#include <string_view>

#include "common/core/control/controller_registry.hpp"
#include "common/core/metrics/claims.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "ffteleop/version.hpp"
#include "lab/report/report.hpp"

namespace ffteleop {

namespace {

// Every string a recording holds (header fields, paths, scenario names) is
// untrusted: it goes into the Markdown only through md_text(), md_code() or
// fenced(), so that it reads as the text it is and never as markup, in
// report.md and in report.html alike (lab/scripts/markdown_to_html.py also renders
// no raw HTML).

// Text for a Markdown paragraph or table cell: the characters HTML and
// Markdown give a meaning (< > & | ` * [ ] \) as character references, line
// breaks and other control characters as spaces. (An underscore inside a
// word is no emphasis to Python-Markdown: paths keep theirs.)
std::string md_text(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '|':
      case '`':
      case '*':
      case '[':
      case ']':
      case '\\':
        out += "&#" + std::to_string(static_cast<int>(ch)) + ";";
        break;
      default:
        out += static_cast<unsigned char>(ch) < 0x20 || ch == '\x7f' ? ' ' : ch;
    }
  }
  return out;
}

// An inline code span holding `text` exactly (its HTML escaped by the
// renderer): delimited by more backticks than any run inside, padded when it
// starts or ends with one; line breaks and control characters as spaces.
std::string md_code(std::string_view text) {
  std::string body;
  std::size_t longest = 0;
  std::size_t run = 0;
  for (const char ch : text) {
    run = ch == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
    body += static_cast<unsigned char>(ch) < 0x20 || ch == '\x7f' ? ' ' : ch;
  }
  if (body.empty()) return "—";
  const std::string fence(longest + 1, '`');
  const bool pad = body.front() == '`' || body.back() == '`';
  return fence + (pad ? " " : "") + body + (pad ? " " : "") + fence;
}

// A fenced code block whose fence is longer than any run of backticks in `text`.
std::string fenced(const std::string& text, const std::string& info) {
  std::size_t longest = 0;
  std::size_t run = 0;
  for (const char ch : text) {
    run = ch == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  const std::string fence(std::max<std::size_t>(3, longest + 1), '`');
  std::string body = text;
  if (body.empty() || body.back() != '\n') body += '\n';
  return fence + info + "\n" + body + fence + "\n";
}

std::string utc_time(std::int64_t ns) {
  if (ns <= 0) return "—";
  const std::time_t seconds = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%02d.%03d UTC", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(ns / 1'000'000 % 1000));
  return buf;
}

// The recorded command line, re-quoted when the header has argv itself.
std::string recorded_command(const RecordingHeader& h) {
  if (!h.argv.empty()) return shell_join(h.argv);
  return h.command_line;
}

std::string delay_row(const char* what, const std::optional<DelayStats>& d) {
  if (!d) return std::string("| ") + what + " | no recording | | | | | |\n";
  if (d->count == 0) return std::string("| ") + what + " | 0 | — | — | — | — | — |\n";
  char buf[200];
  std::snprintf(buf, sizeof buf, "| %s | %zu | %.3f | %.3f | %.3f | %.3f | %.3f |\n", what,
                d->count, d->mean_ms, d->p50_ms, d->p90_ms, d->p99_ms, d->max_ms);
  return buf;
}

std::string side_text(const SideSummary& s, bool slave) {
  std::ostringstream out;
  out << s.samples_received << (slave ? " commands" : " states") << " received; rejected:";
  for (int r = 1; r < kRejectReasonCount; ++r) {
    out << (r > 1 ? "," : "") << " " << reject_reason_name(static_cast<RejectReason>(r)) << " "
        << s.rejected[r];
  }
  const auto events = [&](EventKind k) { return s.events[static_cast<std::size_t>(k)]; };
  out << "; events: deadline missed " << events(EventKind::kDeadlineMissed) << ", liveliness lost "
      << events(EventKind::kLivelinessLost) << ", loop overruns "
      << events(EventKind::kLoopOverrun);
  if (slave) {
    out << ", status changes " << events(EventKind::kStatusChanged) << "; SAFE_HOLD "
        << s.safe_hold_s << " s, FAULT " << s.fault_s << " s within the scenario";
  }
  out << "; recording: " << s.records << " records, " << read_stop_name(s.stop)
      << (s.closed ? ", closed" : ", not closed") << ", " << s.dropped << " dropped.";
  return out.str();
}

void claims_section(std::ostringstream& md, const RecordingReportInput& input) {
  md << "## The paper's claims\n\n";
  // The claims compare the controllers playing the paper's roles (the registry's paper_role).
  std::map<std::string, const RunAnalysis*> first;
  std::vector<std::string> duplicates;
  for (const RecordingReportRun& run : input.runs) {
    const RunAnalysis& a = *run.analysis;
    if (!a.metrics || !a.scenario) continue;
    if (controller_registry().find(a.controller) == nullptr) continue;
    if (!first.emplace(a.controller, &a).second) duplicates.push_back(run.label);
  }
  std::vector<std::string> kinds;
  std::vector<std::string> missing;
  for (const char* role : {"A", "B", "C"}) {
    const ControllerEntry* e = controller_for_role(role);
    const std::string name = e ? std::string(e->name) : std::string("(role ") + role + ")";
    kinds.push_back(name);
    if (first.count(name) == 0) missing.push_back("`" + name + "`");
  }
  if (!missing.empty()) {
    md << "No claim table: the claims (paper §V) compare tuning functions (C) with direct force "
          "(A) and backstepping without tuning functions (B), and these recordings lack ";
    for (std::size_t i = 0; i < missing.size(); ++i) {
      md << (i == 0 ? "" : i + 1 == missing.size() ? " and " : ", ") << missing[i];
    }
    md << ". Record them (e.g. `ffteleop run --controller all`) and pass every slave "
          "recording.\n\n";
    return;
  }
  const Scenario& scenario = *first.at(kinds[2])->scenario;
  const std::string text = to_text(scenario);
  for (const std::string& k : kinds) {
    if (to_text(*first.at(k)->scenario) != text) {
      md << "No claim table: the recordings of `" << kinds[0] << "`, `" << kinds[1] << "` and `"
         << kinds[2]
         << "` ran different scenarios (see below), and the claims compare the controllers on "
            "one.\n\n";
      return;
    }
  }
  ConfigurationResult c;
  c.label = scenario.name + " live";
  c.changes = scenario_changes(scenario, preset_scenario("paper"));
  for (const std::string& k : kinds) c.metrics.put(k, *first.at(k)->metrics);
  md << claim_table_markdown({c}) << "\n";
  if (c.changes.empty()) {
    md << "The recordings ran the literal configuration (the `paper` preset).\n\n";
  } else {
    md << "The recordings ran the `paper` preset with these changes, so the verdicts are not "
          "the literal configuration's:\n\n";
    for (const std::string& change : c.changes) md << "- " << md_code(change) << "\n";
    md << "\n";
  }
  if (!duplicates.empty()) {
    md << "Controllers with several recordings: the table uses the first of each (not";
    for (const std::string& d : duplicates) md << " " << md_code(d);
    md << ").\n\n";
  }
}

void header_rows(std::ostringstream& md, const Recording* slave, const Recording* master) {
  const auto cell = [](const Recording* r, auto get) { return r ? get(*r) : std::string("—"); };
  const auto row = [&](const char* name, auto get) {
    md << "| " << name << " | " << cell(slave, get) << " | " << cell(master, get) << " |\n";
  };
  md << "| | slave | master |\n|---|---|---|\n";
  row("recording", [](const Recording& r) { return md_code(r.path); });
  row("controller", [](const Recording& r) {
    return r.header.controller.empty() ? std::string("—") : md_text(r.header.controller);
  });
  row("ffteleop", [](const Recording& r) { return md_text(r.header.ffteleop_version); });
  row("host", [](const Recording& r) { return md_text(r.header.host); });
  row("pid", [](const Recording& r) { return std::to_string(r.header.pid); });
  row("started", [](const Recording& r) { return utc_time(r.header.start_realtime_ns); });
  row("loop period", [](const Recording& r) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g ms", static_cast<double>(r.header.loop_period_ns) / 1e6);
    return std::string(buf);
  });
  row("format version", [](const Recording& r) { return std::to_string(r.header.format_version); });
}

// The scenario a recording ran, as to_text() prints it; the header's own text
// (with the reason) when it does not parse.
std::string scenario_block(const Recording& r, std::string* error) {
  try {
    return to_text(recording_scenario(r));
  } catch (const ConfigError& e) {
    *error = e.what();
    return r.header.scenario_text;
  }
}

void reproduction_section(std::ostringstream& md, const RecordingReportInput& input) {
  md << "## Reproducing this report\n\nThis report was written by (working directory "
     << md_code(input.working_directory) << "):\n\n"
     << fenced(input.command_line, "sh") << "\n"
     << "Each run's recordings came from the commands below, as their headers record them "
        "(`ffteleop run` starts them this way, with the scenario in a `--config` file). Save a "
        "run's scenario block as `scenario.pbtxt` and pass `--config scenario.pbtxt` to "
        "`ffteleop-slave` and `ffteleop-master`, or to `ffteleop sim` for the offline run of "
        "the same scenario. A link impairment between them (`ffteleop-netem`) is not in these "
        "recordings.\n\n";
  for (const RecordingReportRun& run : input.runs) {
    const RunAnalysis& a = *run.analysis;
    const Recording* slave = a.recordings.slave;
    const Recording* master = a.recordings.master;
    md << "### Run " << md_code(run.label) << "\n\n";
    header_rows(md, slave, master);
    md << "\nCommand lines:\n\n";
    std::string commands;
    for (const Recording* r : {slave, master}) {
      if (r == nullptr) continue;
      commands += recorded_command(r->header) + "\n";
    }
    md << fenced(commands, "sh") << "\n";
    const auto legacy = [](const Recording* r) { return r && r->header.argv.empty(); };
    if (legacy(slave) || legacy(master)) {
      md << "(A recording older than the header's `argv` field keeps its command line joined by "
            "spaces, so an argument that contained spaces cannot be told apart.)\n\n";
    }
    std::string slave_error, master_error;
    const std::string slave_text = slave ? scenario_block(*slave, &slave_error) : "";
    const std::string master_text = master ? scenario_block(*master, &master_error) : "";
    const auto block = [&](const char* whose, const std::string& text, const std::string& error) {
      md << "Scenario " << whose << ", in protobuf text format (idl/scenario.proto):\n\n";
      if (!error.empty()) {
        md << "It does not parse (" << md_text(error) << "); the header's text as recorded:\n\n";
      }
      md << fenced(text, "pbtxt") << "\n";
    };
    if (slave && master && slave_text == master_text && slave_error.empty()) {
      block("of the slave and the master, the same", slave_text, slave_error);
    } else {
      if (slave) block("of the slave", slave_text, slave_error);
      if (master) block("of the master", master_text, master_error);
    }
  }
}

}  // namespace

std::string recording_report_markdown(const RecordingReportInput& input) {
  std::ostringstream md;
  md << "# ffteleop report: live recordings\n\n"
     << input.recording_count << " recording" << (input.recording_count == 1 ? "" : "s") << " of "
     << input.runs.size() << " run" << (input.runs.size() == 1 ? "" : "s")
     << ", analysed by `ffteleop` " << kVersion
     << ". The metrics come from each slave's recorded trajectory, by the same code as the "
        "offline simulator's; t = 0 is the master's command seq 1. The two sides' stamps are "
        "compared directly, so they assume one clock (one host, or hosts synchronised by "
        "PTP/NTP).\n\n";

  std::vector<std::string> warnings;
  for (const RecordingReportRun& run : input.runs) {
    for (const std::string& w : run.analysis->warnings) warnings.push_back(w);
  }
  if (!warnings.empty()) {
    md << "## Warnings\n\n";
    for (const std::string& w : warnings) md << "- " << md_text(w) << "\n";
    md << "\nA recording cut short (a crash, a kill) is read up to its last complete record: the "
          "figures below cover what it holds.\n\n";
  }

  md << "## Metrics\n\n";
  std::vector<LabeledMetrics> rows;
  std::vector<std::string> without;
  for (const RecordingReportRun& run : input.runs) {
    const RunAnalysis& a = *run.analysis;
    if (a.metrics) {
      rows.push_back({run.label, a.recordings.slave->path, *a.metrics});
    } else {
      without.push_back(md_code(run.label));
    }
  }
  if (rows.empty()) {
    md << "No slave recording, so no trajectory and no metrics.\n\n";
  } else {
    md << "docs/model.md §8 metrics of each slave recording (\"not reached\": the run never got "
          "there within the scenario's duration).\n\n"
       << metrics_rows_markdown(rows) << "\n";
  }
  if (!without.empty() && !rows.empty()) {
    md << "Without a slave recording (no trajectory):";
    for (const std::string& w : without) md << " " << w;
    md << ".\n\n";
  }

  claims_section(md, input);

  md << "## Figures\n\n";
  if (input.figures.empty()) {
    md << "None: " << input.figures_note << ".\n\n";
  } else {
    md << "The slave trajectories in the paper's style (Figs. 3–6), every run overlaid.\n\n";
    for (const std::string& f : input.figures) md << "![" << f << "](" << f << ")\n\n";
  }

  md << "## Measured delays\n\n"
     << "One-way delays are reception − the sample's own `stamp_ns` (set by its sender), end to "
        "end through any relay; the round trip is a state's reception − the stamp of the "
        "command it echoes. Every received sample counts, accepted or not. Percentiles are "
        "nearest-rank (each is a measured value).\n\n";
  for (const RecordingReportRun& run : input.runs) {
    const RunAnalysis& a = *run.analysis;
    md << "### " << md_code(run.label) << "\n\n"
       << "| path (ms) | samples | mean | p50 | p90 | p99 | max |\n"
       << "|---|---|---|---|---|---|---|\n"
       << delay_row("forward: master → slave (commands)", a.forward_delay)
       << delay_row("backward: slave → master (states)", a.backward_delay)
       << delay_row("round trip (echoed command stamp)", a.round_trip) << "\n";
    if (!run.delays_figure.empty()) {
      md << "![" << run.delays_figure << "](" << run.delays_figure << ")\n\n";
    }
    md << "Per-sample delays: [" << run.delays_csv << "](" << run.delays_csv << ")";
    if (!run.trace_csv.empty()) {
      md << "; trajectory: [" << run.trace_csv << "](" << run.trace_csv << ")";
    }
    md << ". t = 0: " << (a.origin ? a.origin->source : std::string("none (no command)"))
       << ".\n\n";
    if (a.slave_side) md << "Slave: " << side_text(*a.slave_side, true) << "\n\n";
    if (a.master_side) md << "Master: " << side_text(*a.master_side, false) << "\n\n";
  }
  const bool no_histograms =
      std::all_of(input.runs.begin(), input.runs.end(),
                  [](const RecordingReportRun& r) { return r.delays_figure.empty(); });
  if (no_histograms && !input.runs.empty()) {
    md << "No delay histograms: " << input.figures_note << ".\n\n";
  }

  reproduction_section(md, input);
  return md.str();
}

}  // namespace ffteleop
