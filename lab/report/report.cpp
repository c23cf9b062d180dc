#include "lab/report/report.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "common/core/control/controller_registry.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "ffteleop/version.hpp"

namespace ffteleop {

namespace {

std::string fmt(const std::optional<double>& v, double scale, int precision = 3) {
  if (!v) return "—";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", precision, *v * scale);
  return buf;
}

std::string claim_cell(const ClaimCheck& c) {
  std::string measured = c.measured ? fmt(c.measured, 1.0, 3) : "n/a";
  return measured + " — **" + std::string(verdict_name(c.verdict)) + "**";
}

struct MetricRow {
  const char* name;
  const char* unit;
  double scale;
  std::optional<double> Metrics::*optional_field;
  double Metrics::*plain_field;
};

const MetricRow kMetricRows[] = {
    {"rise_time_s", "s", 1, &Metrics::rise_time_s, nullptr},
    {"max ẋ after puncture", "mm/s", 1e3, &Metrics::max_velocity_after_puncture_mps, nullptr},
    {"puncture_overshoot_mps", "mm/s", 1e3, &Metrics::puncture_overshoot_mps, nullptr},
    {"collision_settling_s (5 %)", "s", 1, &Metrics::collision_settling_s, nullptr},
    {"collision_settling_20_s", "s", 1, &Metrics::collision_settling_20_s, nullptr},
    {"impact_force_n", "mN", 1e3, &Metrics::impact_force_n, nullptr},
    {"peak_contact_force_n", "mN", 1e3, &Metrics::peak_contact_force_n, nullptr},
    {"final Fm", "mN", 1e3, nullptr, &Metrics::final_measured_force_n},
    {"control_tv_n", "mN", 1e3, nullptr, &Metrics::control_tv_n},
    {"max_abs_fc_dot_nps", "mN/s", 1e3, nullptr, &Metrics::max_abs_fc_dot_nps},
    // Transparency (docs/passivity.md, "Transparency").
    {"force_error_rms_n", "mN", 1e3, nullptr, &Metrics::force_error_rms_n},
    {"contact_force_error_rms_n", "mN", 1e3, &Metrics::contact_force_error_rms_n, nullptr},
    {"max_abs_position_drift_m", "mm", 1e3, &Metrics::max_abs_position_drift_m, nullptr},
    {"dissipated_energy_j", "µJ", 1e6, nullptr, &Metrics::dissipated_energy_j},
};

std::string metric_cell(const Metrics& m, const MetricRow& row) {
  if (row.optional_field != nullptr) {
    const auto& v = m.*(row.optional_field);
    if (!v) return "not reached";
    return fmt(v, row.scale);
  }
  return fmt(m.*(row.plain_field), row.scale);
}

std::string metrics_table(const ControllerMetrics& m) {
  std::ostringstream out;
  out << "| metric | unit |";
  for (const NamedMetrics& r : m.runs) {
    const ControllerEntry* e = controller_registry().find(r.controller);
    out << " " << r.controller
        << (e && !e->paper_role.empty() ? " (" + std::string(e->paper_role) + ")" : "") << " |";
  }
  out << "\n|---|---|";
  for (std::size_t i = 0; i < m.runs.size(); ++i) out << "---|";
  out << "\n";
  for (const MetricRow& row : kMetricRows) {
    out << "| `" << row.name << "` | " << row.unit << " |";
    for (const NamedMetrics& r : m.runs) out << " " << metric_cell(r.metrics, row) << " |";
    out << "\n";
  }
  if (!m.all_finite()) {
    out << "\nA run produced non-finite values and was stopped: its metrics cover only the "
           "time before.\n";
  }
  return out.str();
}

// to_text() as a map from field path ("simulation.duration_s") to value, in order.
std::vector<std::pair<std::string, std::string>> flat_fields(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> fields;
  std::vector<std::string> blocks;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t begin = line.find_first_not_of(' ');
    if (begin == std::string::npos) continue;
    line.erase(0, begin);
    if (line == "}") {
      if (!blocks.empty()) blocks.pop_back();
    } else if (line.size() > 2 && line.compare(line.size() - 2, 2, " {") == 0) {
      blocks.push_back(line.substr(0, line.size() - 2));
    } else if (const std::size_t colon = line.find(": "); colon != std::string::npos) {
      std::string path;
      for (const std::string& b : blocks) path += b + ".";
      fields.emplace_back(path + line.substr(0, colon), line.substr(colon + 2));
    }
  }
  return fields;
}

bool shell_safe(const std::string& word) {
  if (word.empty()) return false;
  for (const char ch : word) {
    const auto c = static_cast<unsigned char>(ch);
    if (!std::isalnum(c) && std::string_view("-_./=:,+@%").find(ch) == std::string_view::npos) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string metrics_rows_markdown(const std::vector<LabeledMetrics>& rows) {
  std::ostringstream out;
  out << "| run | recording |";
  for (const MetricRow& m : kMetricRows) out << " `" << m.name << "` (" << m.unit << ") |";
  out << "\n|---|---|";
  for (std::size_t i = 0; i < std::size(kMetricRows); ++i) out << "---|";
  out << "\n";
  bool all_finite = true;
  for (const LabeledMetrics& r : rows) {
    out << "| `" << r.label << "` | `" << r.source << "` |";
    for (const MetricRow& m : kMetricRows) out << " " << metric_cell(r.metrics, m) << " |";
    out << "\n";
    all_finite = all_finite && r.metrics.finite;
  }
  if (!all_finite) {
    out << "\nA run produced non-finite values: its metrics cover only the time before.\n";
  }
  return out.str();
}

std::vector<std::string> scenario_changes(const Scenario& s, const Scenario& base) {
  const auto ours = flat_fields(to_text(s));
  const auto theirs = flat_fields(to_text(base));
  std::vector<std::string> changes;
  for (const auto& [path, value] : ours) {
    if (path == "name") continue;
    const auto it = std::find_if(theirs.begin(), theirs.end(),
                                 [&path = path](const auto& f) { return f.first == path; });
    const std::string before = it == theirs.end() ? "(unset)" : it->second;
    if (before != value) changes.push_back(path + ": " + before + " -> " + value);
  }
  return changes;
}

std::string shell_join(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& word : argv) {
    if (!line.empty()) line += ' ';
    if (shell_safe(word)) {
      line += word;
      continue;
    }
    line += '\'';
    for (const char ch : word) {
      if (ch == '\'') {
        line += "'\\''";
      } else {
        line += ch;
      }
    }
    line += '\'';
  }
  return line;
}

std::string claim_table_markdown(const std::vector<ConfigurationResult>& configurations) {
  std::vector<std::vector<ClaimCheck>> checks;
  for (const auto& c : configurations) checks.push_back(check_claims(c.metrics));
  std::ostringstream out;
  out << "| claim (paper §V) | metric | paper's figure |";
  for (const auto& c : configurations) {
    out << " measured: `" << c.label << "`" << (c.changes.empty() ? " (literal)" : "") << " |";
  }
  out << "\n|---|---|---|";
  for (std::size_t i = 0; i < configurations.size(); ++i) out << "---|";
  out << "\n";
  if (checks.empty()) return out.str();
  for (std::size_t row = 0; row < checks.front().size(); ++row) {
    const ClaimCheck& first = checks.front()[row];
    out << "| " << first.claim << " | `" << first.metric << "` | " << first.paper << " |";
    for (const auto& column : checks) out << " " << claim_cell(column[row]) << " |";
    out << "\n";
  }
  out << "\nThe paper's roles: " << claim_roles_text() << ".";
  out << " Ratios are C / baseline of the metric (rise time: C's value in seconds); lower is "
         "better. *reproduced*: within ±"
      << kRatioTolerance
      << " of the paper's ratio (smoothness: C / baseline ≤ 1 + that; rise time: C fastest and "
         "within 0.25 s of 1.5 s); "
         "*direction only*: C is at least "
      << kMeaningfulImprovement * 100
      << " % better, but by far less (or more) than claimed; *not reproduced*: C is not "
         "meaningfully better (or never settles); *undefined*: a run never reached the state the "
         "metric needs.\n";
  return out.str();
}

void write_report(const std::string& dir, const std::vector<ConfigurationResult>& configurations,
                  const std::string& command_line) {
  std::ostringstream out;
  out << "# ffteleop reproduction report\n\n"
      << "Richert, Macnab & Pieper, *Force-Force Bilateral Haptic Control Using Adaptive "
         "Backstepping with Tuning Functions*, reproduced by `ffteleop` "
      << kVersion << " in the offline, deterministic simulator (virtual time, RK4).\n\n"
      << "Produced by:\n\n```\n"
      << command_line << "\n```\n\n"
      << "The literal configuration uses the paper's stated parameters with the decisions of "
         "docs/model.md §7; every other configuration names each parameter it changes. None is "
         "presented as the literal one.\n\n";

  out << "## The paper's claims\n\n" << claim_table_markdown(configurations) << "\n";

  out << "### What does not reproduce\n\n";
  for (const auto& c : configurations) {
    std::vector<std::string> failed;
    std::vector<std::string> held;
    for (const ClaimCheck& check : check_claims(c.metrics)) {
      (check.verdict == ClaimVerdict::kReproduced ? held : failed)
          .push_back(check.claim + " (" + std::string(verdict_name(check.verdict)) + ")");
    }
    out << "- **" << c.label << "**: " << held.size() << " of " << held.size() + failed.size()
        << " claims reproduce.";
    if (!failed.empty()) {
      out << " Not reproduced:";
      for (std::size_t i = 0; i < failed.size(); ++i) out << (i ? "; " : " ") << failed[i];
      out << ".";
    }
    out << "\n";
  }
  out << "\n";

  for (const auto& c : configurations) {
    out << "## Configuration `" << c.label << "`\n\n";
    if (!c.rationale.empty()) out << c.rationale << "\n\n";
    if (c.changes.empty()) {
      out << "Parameters: the literal reference configuration, unchanged.\n\n";
    } else {
      out << "Changes from the literal configuration:\n\n";
      for (const std::string& change : c.changes) out << "- `" << change << "`\n";
      out << "\n";
    }
    out << metrics_table(c.metrics) << "\n";
    for (const std::string& figure : c.figures) {
      out << "![" << figure << "](" << c.figure_dir << "/" << figure << ")\n\n";
    }
  }

  const std::string path = dir + "/report.md";
  std::ofstream file(path);
  file << out.str();
  file.close();
  if (!file) throw std::runtime_error(path + ": cannot write the report");
}

std::string lab_command_line(int argc, char** argv) {
  std::vector<std::string> words = {"ffteleop"};
  words.insert(words.end(), argv, argv + argc);
  return shell_join(words);
}

}  // namespace ffteleop
