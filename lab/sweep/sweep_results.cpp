#include "lab/sweep/sweep_results.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <variant>

#include "common/edge/config/scenario_schema.hpp"
#include "idl/scenario.pb.h"
#include "lab/analysis/metrics_json.hpp"
#include "lab/sweep/row_files.hpp"

namespace ffteleop {

namespace fs = std::filesystem;
using row_files::complete_lines;
using row_files::csv_columns;
using row_files::open_or_throw;
using row_files::parse_csv_row;
using row_files::parse_json_row;
using row_files::ParsedRow;
using row_files::write_or_throw;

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

namespace {

constexpr const char* kTimingHeader = "index,key,digest,wall_time_s";

struct FileRows {
  bool header_matches = false;
  std::size_t found = 0;  // data lines of results.csv
  std::vector<ParsedRow> csv, json;
};

// The complete, well-formed rows of both files, in file order.
FileRows read_files(const std::string& csv_path, const std::string& jsonl_path,
                    const std::string& header) {
  FileRows f;
  const std::vector<std::string> csv_lines = complete_lines(csv_path);
  if (!csv_lines.empty()) f.found = csv_lines.size() - 1;
  if (!csv_lines.empty() && csv_lines.front() == header) {
    f.header_matches = true;
    const std::size_t columns = csv_columns(header);
    for (std::size_t i = 1; i < csv_lines.size(); ++i) {
      auto row = parse_csv_row(csv_lines[i]);
      if (row && csv_columns(csv_lines[i]) == columns) f.csv.push_back(std::move(*row));
    }
    for (const std::string& line : complete_lines(jsonl_path)) {
      if (auto row = parse_json_row(line)) f.json.push_back(std::move(*row));
    }
  }
  return f;
}

// timing.csv: wall time by key and digest.
std::map<std::pair<std::string, std::string>, double> read_timing(const std::string& path) {
  std::map<std::pair<std::string, std::string>, double> times;
  const std::vector<std::string> lines = complete_lines(path);
  if (lines.empty() || lines.front() != kTimingHeader) return times;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto row = parse_csv_row(lines[i]);
    if (!row) continue;
    const std::size_t comma = row->rest.rfind(',');
    const std::string value = row->rest.substr(comma + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (!value.empty() && end == value.c_str() + value.size() && std::isfinite(v)) {
      times[{row->key, row->digest}] = v;
    }
  }
  return times;
}

std::string csv_line(const StoredRow& row) {
  return std::to_string(row.index) + "," + row.csv + "\n";
}
std::string json_line(const StoredRow& row) {
  return "{\"index\": " + std::to_string(row.index) + ", " + row.json + "\n";
}
std::string timing_line(const StoredRow& row) {
  return std::to_string(row.index) + "," + row.key + "," + row.digest + "," +
         (row.wall_time_s ? number(*row.wall_time_s) : std::string()) + "\n";
}

std::string timing_file(const std::string& dir) { return (fs::path(dir) / "timing.csv").string(); }

// Writes the three files afresh beside the old ones and renames them over
// (row_files::replace_files). `rows` in index order.
template <typename Rows>
void write_files(const std::string& dir, const std::string& header, const Rows& rows) {
  const std::string csv_path = (fs::path(dir) / "results.csv").string();
  const std::string jsonl_path = (fs::path(dir) / "results.jsonl").string();
  const std::string timing_path = timing_file(dir);
  std::string csv = header + "\n", jsonl, timing = std::string(kTimingHeader) + "\n";
  for (const StoredRow& row : rows) {
    csv += csv_line(row);
    jsonl += json_line(row);
    timing += timing_line(row);
  }
  row_files::replace_files({{jsonl_path, jsonl}, {csv_path, csv}, {timing_path, timing}});
}

}  // namespace

StoredResults read_stored_results(const std::string& dir, const std::string& csv_header) {
  StoredResults out;
  const FileRows f = read_files((fs::path(dir) / "results.csv").string(),
                                (fs::path(dir) / "results.jsonl").string(), csv_header);
  out.header_matches = f.header_matches;
  // A key's last line in each file counts (as a store appends them).
  std::map<std::string, const ParsedRow*> json_by_key;
  for (const ParsedRow& row : f.json) json_by_key[row.key] = &row;
  std::map<std::string, const ParsedRow*> csv_by_key;
  for (const ParsedRow& row : f.csv) csv_by_key[row.key] = &row;
  const auto times = read_timing(timing_file(dir));
  for (const auto& [key, csv] : csv_by_key) {
    const auto json = json_by_key.find(key);
    if (json == json_by_key.end() || json->second->digest != csv->digest ||
        json->second->index != csv->index) {
      continue;
    }
    StoredRow row{csv->index, key, csv->digest, csv->rest, json->second->rest, std::nullopt};
    if (const auto t = times.find({key, csv->digest}); t != times.end())
      row.wall_time_s = t->second;
    out.rows.push_back(std::move(row));
  }
  std::sort(out.rows.begin(), out.rows.end(),
            [](const StoredRow& a, const StoredRow& b) { return a.index < b.index; });
  return out;
}

void write_sweep_results(const std::string& dir, const std::string& csv_header,
                         const std::vector<StoredRow>& rows) {
  fs::create_directories(dir);
  std::vector<StoredRow> sorted = rows;
  std::sort(sorted.begin(), sorted.end(),
            [](const StoredRow& a, const StoredRow& b) { return a.index < b.index; });
  write_files(dir, csv_header, sorted);
}

namespace {

std::vector<const SweepPoint*> all_points(const std::vector<SweepPoint>& points) {
  std::vector<const SweepPoint*> out;
  out.reserve(points.size());
  for (const SweepPoint& p : points) out.push_back(&p);
  return out;
}

}  // namespace

SweepStore::SweepStore(const std::string& dir, std::string csv_header,
                       const std::vector<SweepPoint>& points)
    : SweepStore(dir, std::move(csv_header), all_points(points)) {}

SweepStore::SweepStore(const std::string& dir, std::string csv_header,
                       const std::vector<const SweepPoint*>& points)
    : dir_(dir), header_(std::move(csv_header)) {
  fs::create_directories(dir_);
  std::map<std::string, const SweepPoint*> by_key;
  for (const SweepPoint* p : points) by_key[p->key] = p;
  auto point_of = [&](const ParsedRow& row) -> const SweepPoint* {
    const auto it = by_key.find(row.key);
    if (it == by_key.end() || it->second->digest != row.digest) return nullptr;
    return it->second;
  };

  const FileRows f = read_files(csv_path(), jsonl_path(), header_);
  std::map<std::size_t, std::string> csv_rows;
  for (const ParsedRow& row : f.csv) {
    if (const SweepPoint* p = point_of(row)) csv_rows[p->index] = row.rest;
  }
  const auto times = read_timing(timing_path());
  for (const ParsedRow& row : f.json) {
    const SweepPoint* p = point_of(row);
    if (p == nullptr) continue;
    const auto csv = csv_rows.find(p->index);
    if (csv == csv_rows.end()) continue;
    StoredRow stored{p->index, p->key, p->digest, csv->second, row.rest, std::nullopt};
    if (const auto t = times.find({p->key, p->digest}); t != times.end()) {
      stored.wall_time_s = t->second;
    }
    rows_[p->index] = std::move(stored);
  }
  reused_ = rows_.size();
  discarded_ = f.found > reused_ ? f.found - reused_ : 0;
  rewrite();
}

SweepStore::~SweepStore() { close_files(); }

void SweepStore::close_files() {
  for (std::FILE** f : {&csv_, &jsonl_, &timing_}) {
    if (*f != nullptr) std::fclose(*f);
    *f = nullptr;
  }
}

std::string SweepStore::csv_path() const { return (fs::path(dir_) / "results.csv").string(); }
std::string SweepStore::jsonl_path() const { return (fs::path(dir_) / "results.jsonl").string(); }
std::string SweepStore::timing_path() const { return timing_file(dir_); }

bool SweepStore::finished(const SweepPoint& point) const {
  const auto it = rows_.find(point.index);
  return it != rows_.end() && it->second.digest == point.digest;
}

void SweepStore::append(const SweepPoint& point, const std::string& csv_row,
                        const std::string& json_row, std::optional<double> wall_time_s) {
  StoredRow row{point.index, point.key, point.digest, csv_row, json_row, wall_time_s};
  // JSON Lines first: a row counts only once it is in both files.
  write_or_throw(jsonl_, json_line(row), jsonl_path());
  write_or_throw(csv_, csv_line(row), csv_path());
  write_or_throw(timing_, timing_line(row), timing_path());
  rows_[point.index] = std::move(row);
}

std::size_t SweepStore::finalize() {
  rewrite();
  return rows_.size();
}

void SweepStore::rewrite() {
  close_files();
  std::vector<StoredRow> rows;
  rows.reserve(rows_.size());
  for (const auto& [index, row] : rows_) rows.push_back(row);
  write_files(dir_, header_, rows);
  csv_ = open_or_throw(csv_path(), "ab");
  jsonl_ = open_or_throw(jsonl_path(), "ab");
  timing_ = open_or_throw(timing_path(), "ab");
}

}  // namespace ffteleop
