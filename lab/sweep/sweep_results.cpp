#include "lab/sweep/sweep_results.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <variant>

#include "common/edge/config/scenario_schema.hpp"
#include "idl/scenario.pb.h"
#include "lab/analysis/metrics_json.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

struct SweepTable::Cell {
  std::string name;
  // monostate: no value (a metric that does not apply, e.g. no contact).
  std::variant<std::monostate, double, bool, std::string> value;
};

namespace {

void add_number(std::vector<SweepTable::Cell>& cells, std::string name,
                const std::optional<double>& v) {
  if (v && std::isfinite(*v)) {
    cells.push_back({std::move(name), *v});
  } else {
    cells.push_back({std::move(name), std::monostate{}});
  }
}

// RFC 4180: quoted only when it must be.
std::string csv_field(const std::string& text) {
  const bool plain = text.find_first_of(",\"\n\r") == std::string::npos &&
                     (text.empty() || (text.front() != ' ' && text.back() != ' '));
  if (plain) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Columns outside quotes, for telling a complete CSV row from a cut one.
std::size_t csv_columns(const std::string& line) {
  std::size_t columns = 1;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) ++columns;
  }
  return quoted ? 0 : columns;
}

// Complete lines only: a last line without its newline was cut by a crash.
std::vector<std::string> complete_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> lines;
  if (!in) return lines;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
    lines.push_back(text.substr(begin, end - begin));
  }
  return lines;
}

struct ParsedRow {
  std::size_t index = 0;
  std::string key, digest, rest;  // rest: the row without its index
};

// "N,key,digest,..." (keys and digests hold no ',' or '"').
std::optional<ParsedRow> parse_csv_row(const std::string& line) {
  const std::size_t a = line.find(',');
  if (a == std::string::npos) return std::nullopt;
  const std::size_t b = line.find(',', a + 1);
  if (b == std::string::npos) return std::nullopt;
  const std::size_t c = line.find(',', b + 1);
  if (c == std::string::npos) return std::nullopt;
  ParsedRow row;
  row.key = line.substr(a + 1, b - a - 1);
  row.digest = line.substr(b + 1, c - b - 1);
  row.rest = line.substr(a + 1);
  return row;
}

// {"index": N, "key": "K", "digest": "D", ...}
std::optional<ParsedRow> parse_json_row(const std::string& line) {
  constexpr std::string_view kIndex = "{\"index\": ";
  constexpr std::string_view kKey = "\"key\": \"";
  constexpr std::string_view kDigest = "\", \"digest\": \"";
  if (!line.starts_with(kIndex) || !line.ends_with("}")) return std::nullopt;
  const std::size_t comma = line.find(", ", kIndex.size());
  if (comma == std::string::npos) return std::nullopt;
  ParsedRow row;
  row.rest = line.substr(comma + 2);
  if (!row.rest.starts_with(kKey)) return std::nullopt;
  const std::size_t key_end = row.rest.find('"', kKey.size());
  if (key_end == std::string::npos) return std::nullopt;
  row.key = row.rest.substr(kKey.size(), key_end - kKey.size());
  if (row.rest.compare(key_end, kDigest.size(), kDigest) != 0) return std::nullopt;
  const std::size_t digest_begin = key_end + kDigest.size();
  const std::size_t digest_end = row.rest.find('"', digest_begin);
  if (digest_end == std::string::npos) return std::nullopt;
  row.digest = row.rest.substr(digest_begin, digest_end - digest_begin);
  return row;
}

std::FILE* open_or_throw(const std::string& path, const char* mode) {
  std::FILE* f = std::fopen(path.c_str(), mode);
  if (f == nullptr) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  return f;
}

void write_or_throw(std::FILE* f, const std::string& text, const std::string& path) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0) {
    throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  }
}

}  // namespace

bool is_diverged(const Metrics& metrics, double divergence_speed_mps) {
  return !metrics.finite || metrics.max_abs_velocity_mps > divergence_speed_mps;
}

const std::vector<std::string>& sweep_metric_names() {
  static const std::vector<std::string> names = {
      "rise_time_s",          "puncture_overshoot_mps",    "impact_force_n",
      "collision_settling_s", "collision_settling_20_s",   "control_tv_n",
      "max_abs_fc_dot_nps",   "peak_contact_force_n",      "max_abs_velocity_mps",
      "force_error_rms_n",    "contact_force_error_rms_n", "max_abs_position_drift_m",
      "dissipated_energy_j"};
  return names;
}

SweepTable::SweepTable(const Experiment& experiment) : experiment_(&experiment) {}

std::vector<SweepTable::Cell> SweepTable::cells(const SweepPoint& p, const SweepOutcome& o) const {
  std::vector<Cell> c;
  c.push_back({"key", p.key});
  c.push_back({"digest", p.digest});
  c.push_back({"controller", p.controller});
  for (std::size_t i = 0; i < experiment_->axes.size(); ++i) {
    const SweepAxis& axis = experiment_->axes[i];
    if (axis.is_text()) {
      c.push_back({axis.name, axis_value_text(axis, p.axis_values[i])});
    } else {
      c.push_back({axis.name, p.axis_values[i]});
    }
  }
  c.push_back({"diverged", o.diverged});
  const Metrics& m = o.metrics;
  add_number(c, "rise_time_s", m.rise_time_s);
  add_number(c, "puncture_overshoot_mps", m.puncture_overshoot_mps);
  add_number(c, "impact_force_n", m.impact_force_n);
  add_number(c, "collision_settling_s", m.collision_settling_s);
  add_number(c, "collision_settling_20_s", m.collision_settling_20_s);
  add_number(c, "control_tv_n", m.control_tv_n);
  add_number(c, "max_abs_fc_dot_nps", m.max_abs_fc_dot_nps);
  add_number(c, "peak_contact_force_n", m.peak_contact_force_n);
  add_number(c, "max_abs_velocity_mps", m.max_abs_velocity_mps);
  add_number(c, "max_velocity_after_puncture_mps", m.max_velocity_after_puncture_mps);
  add_number(c, "max_abs_fc_n", m.max_abs_fc_n);
  add_number(c, "final_measured_force_n", m.final_measured_force_n);
  add_number(c, "puncture_time_s", m.puncture_time_s);
  add_number(c, "contact_time_s", m.contact_time_s);
  add_number(c, "duration_s", m.duration_s);
  c.push_back({"finite", m.finite});
  add_number(c, "forward_delay_p50_ms", o.forward_delay_p50_ms);
  add_number(c, "backward_delay_p50_ms", o.backward_delay_p50_ms);
  add_number(c, "round_trip_p50_ms", o.round_trip_p50_ms);
  add_number(c, "safe_hold_s", o.safe_hold_s);
  add_number(c, "wall_time_s", o.wall_time_s);
  // Transparency (docs/passivity.md, "Transparency"), appended so that the
  // older columns keep their places.
  add_number(c, "force_error_rms_n", m.force_error_rms_n);
  add_number(c, "contact_force_error_rms_n", m.contact_force_error_rms_n);
  add_number(c, "max_abs_position_drift_m", m.max_abs_position_drift_m);
  add_number(c, "dissipated_energy_j", m.dissipated_energy_j);
  c.push_back({"forward", p.link ? p.link->forward.text : std::string()});
  c.push_back({"backward", p.link ? p.link->backward.text : std::string()});
  // Every scenario parameter, by the path --set and --print-config use.
  Scenario scenario = p.scenario;
  for (const scenario_schema::Field& f : scenario_schema::fields(scenario)) {
    std::visit(
        [&](auto* target) {
          using T = std::remove_pointer_t<decltype(target)>;
          if constexpr (std::is_same_v<T, double>) {
            c.push_back({f.path, *target});
          } else if constexpr (std::is_same_v<T, int>) {
            c.push_back({f.path, static_cast<double>(*target)});
          } else if constexpr (std::is_same_v<T, std::string>) {
            c.push_back({f.path, *target});
          } else if constexpr (std::is_same_v<T, WaveGuard>) {
            c.push_back({f.path, config::Wave::Guard_Name(static_cast<int>(*target))});
          } else {
            c.push_back({f.path, config::CommandFilter::Mode_Name(static_cast<int>(*target))});
          }
        },
        f.target);
  }
  return c;
}

std::string SweepTable::csv_header() const {
  std::string line = "index";
  SweepPoint any;
  any.axis_values.assign(experiment_->axes.size(), 0.0);
  for (const Cell& cell : cells(any, SweepOutcome{})) {
    line += "," + csv_field(cell.name);
  }
  return line;
}

namespace {

enum class Format { kCsv, kJson };

// One cell's value as CSV (RFC 4180, empty when absent) or JSON (null).
std::string cell_text(const SweepTable::Cell& cell, Format format) {
  return std::visit(
      [&](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          return number(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          return v ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string>) {
          return format == Format::kCsv ? csv_field(v) : json_string(v);
        } else {
          return format == Format::kCsv ? "" : "null";
        }
      },
      cell.value);
}

}  // namespace

std::string SweepTable::csv_row(const SweepPoint& point, const SweepOutcome& outcome) const {
  std::string line;
  bool first = true;
  for (const Cell& cell : cells(point, outcome)) {
    line += (first ? "" : ",") + cell_text(cell, Format::kCsv);
    first = false;
  }
  return line;
}

std::string SweepTable::json_row(const SweepPoint& point, const SweepOutcome& outcome) const {
  std::string line;
  for (const Cell& cell : cells(point, outcome)) {
    line +=
        (line.empty() ? "" : ", ") + json_string(cell.name) + ": " + cell_text(cell, Format::kJson);
  }
  return line + "}";
}

SweepStore::SweepStore(const std::string& dir, std::string csv_header,
                       const std::vector<SweepPoint>& points)
    : dir_(dir), header_(std::move(csv_header)) {
  fs::create_directories(dir_);
  for (const SweepPoint& p : points) index_of_[p.key] = p.index;
  auto point_of = [&](const ParsedRow& row) -> std::optional<std::size_t> {
    const auto it = index_of_.find(row.key);
    if (it == index_of_.end() || points[it->second].digest != row.digest) return std::nullopt;
    return it->second;
  };

  const std::vector<std::string> csv_lines = complete_lines(csv_path());
  std::map<std::size_t, std::string> csv_rows;
  std::size_t found = 0;
  if (!csv_lines.empty() && csv_lines.front() == header_) {
    const std::size_t columns = csv_columns(header_);
    for (std::size_t i = 1; i < csv_lines.size(); ++i) {
      ++found;
      const auto row = parse_csv_row(csv_lines[i]);
      if (!row || csv_columns(csv_lines[i]) != columns) continue;
      if (const auto index = point_of(*row)) csv_rows[*index] = row->rest;
    }
  } else if (!csv_lines.empty()) {
    found += csv_lines.size() - 1;
  }
  for (const std::string& line : complete_lines(jsonl_path())) {
    const auto row = parse_json_row(line);
    if (!row) continue;
    const auto index = point_of(*row);
    if (!index) continue;
    const auto csv = csv_rows.find(*index);
    if (csv == csv_rows.end()) continue;
    rows_[*index] = Row{row->digest, csv->second, row->rest};
  }
  reused_ = rows_.size();
  discarded_ = found > reused_ ? found - reused_ : 0;
  rewrite();
}

SweepStore::~SweepStore() { close_files(); }

void SweepStore::close_files() {
  if (csv_ != nullptr) std::fclose(csv_);
  if (jsonl_ != nullptr) std::fclose(jsonl_);
  csv_ = jsonl_ = nullptr;
}

std::string SweepStore::csv_path() const { return (fs::path(dir_) / "results.csv").string(); }
std::string SweepStore::jsonl_path() const { return (fs::path(dir_) / "results.jsonl").string(); }

bool SweepStore::finished(const SweepPoint& point) const {
  const auto it = rows_.find(point.index);
  return it != rows_.end() && it->second.digest == point.digest;
}

void SweepStore::append(const SweepPoint& point, const std::string& csv_row,
                        const std::string& json_row) {
  const std::string index = std::to_string(point.index);
  // JSON Lines first: a row counts only once it is in both files.
  write_or_throw(jsonl_, "{\"index\": " + index + ", " + json_row + "\n", jsonl_path());
  write_or_throw(csv_, index + "," + csv_row + "\n", csv_path());
  rows_[point.index] = Row{point.digest, csv_row, json_row};
}

std::size_t SweepStore::finalize() {
  rewrite();
  return rows_.size();
}

// Writes both files afresh beside the old ones and renames them over, so that
// an interruption leaves either the old or the new files, never half of one.
void SweepStore::rewrite() {
  close_files();
  const std::string csv_tmp = csv_path() + ".tmp", jsonl_tmp = jsonl_path() + ".tmp";
  std::string csv = header_ + "\n", jsonl;
  for (const auto& [index, row] : rows_) {
    csv += std::to_string(index) + "," + row.csv + "\n";
    jsonl += "{\"index\": " + std::to_string(index) + ", " + row.json + "\n";
  }
  for (const auto& [path, text] : {std::pair{csv_tmp, csv}, std::pair{jsonl_tmp, jsonl}}) {
    std::FILE* f = open_or_throw(path, "wb");
    try {
      write_or_throw(f, text, path);
    } catch (...) {
      std::fclose(f);
      throw;
    }
    std::fclose(f);
  }
  fs::rename(jsonl_tmp, jsonl_path());
  fs::rename(csv_tmp, csv_path());
  csv_ = open_or_throw(csv_path(), "ab");
  jsonl_ = open_or_throw(jsonl_path(), "ab");
}

}  // namespace ffteleop
