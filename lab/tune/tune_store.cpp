#include "lab/tune/tune_store.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "lab/sweep/row_files.hpp"

namespace ffteleop {

namespace fs = std::filesystem;
using row_files::complete_lines;
using row_files::open_or_throw;
using row_files::parse_json_row;
using row_files::write_or_throw;

namespace {

std::optional<double> number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return std::nullopt;
  return v;
}

}  // namespace

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

SweepOutcome outcome_from_csv(const std::vector<std::string>& columns,
                              const std::vector<std::string>& fields) {
  SweepOutcome o;
  Metrics& m = o.metrics;
  for (std::size_t i = 0; i < columns.size() && i < fields.size(); ++i) {
    const std::string& name = columns[i];
    const std::string& text = fields[i];
    const std::optional<double> v = number(text);
    auto opt = [&](const char* n, std::optional<double>& slot) {
      if (name == n) slot = v;
    };
    auto plain = [&](const char* n, double& slot) {
      if (name == n) slot = v.value_or(0.0);
    };
    opt("rise_time_s", m.rise_time_s);
    opt("puncture_time_s", m.puncture_time_s);
    opt("contact_time_s", m.contact_time_s);
    opt("max_velocity_after_puncture_mps", m.max_velocity_after_puncture_mps);
    opt("puncture_overshoot_mps", m.puncture_overshoot_mps);
    opt("impact_force_n", m.impact_force_n);
    opt("peak_contact_force_n", m.peak_contact_force_n);
    opt("collision_settling_s", m.collision_settling_s);
    opt("collision_settling_20_s", m.collision_settling_20_s);
    plain("final_measured_force_n", m.final_measured_force_n);
    plain("control_tv_n", m.control_tv_n);
    plain("max_abs_fc_dot_nps", m.max_abs_fc_dot_nps);
    plain("max_abs_fc_n", m.max_abs_fc_n);
    plain("max_abs_velocity_mps", m.max_abs_velocity_mps);
    plain("duration_s", m.duration_s);
    plain("force_error_rms_n", m.force_error_rms_n);
    opt("contact_force_error_rms_n", m.contact_force_error_rms_n);
    opt("max_abs_position_drift_m", m.max_abs_position_drift_m);
    plain("dissipated_energy_j", m.dissipated_energy_j);
    plain("wall_time_s", o.wall_time_s);
    if (name == "finite") m.finite = text == "true";
    if (name == "diverged") o.diverged = text == "true";
  }
  return o;
}

TuneStore::TuneStore(const std::string& dir, const SweepTable& table)
    : dir_(dir), table_(&table), header_(table.csv_header()) {
  fs::create_directories(dir_);
  columns_ = split_csv_line(header_);
  const std::vector<std::string> csv_lines = complete_lines(csv_path());
  std::map<std::pair<std::string, std::string>, std::string> json;  // (key, digest) -> rest
  for (const std::string& line : complete_lines(jsonl_path())) {
    if (const auto row = parse_json_row(line)) json[{row->key, row->digest}] = row->rest;
  }
  if (!csv_lines.empty() && csv_lines.front() == header_) {
    for (std::size_t i = 1; i < csv_lines.size(); ++i) {
      std::vector<std::string> fields = split_csv_line(csv_lines[i]);
      if (fields.size() != columns_.size() || fields.size() < 3) continue;
      const auto j = json.find({fields[1], fields[2]});
      if (j == json.end()) continue;  // a row counts once it is in both files
      const std::size_t comma = csv_lines[i].find(',');
      Row row{fields[2], csv_lines[i].substr(comma + 1), j->second,
              outcome_from_csv(columns_, fields), next_order_++};
      rows_[fields[1]] = std::move(row);
    }
  }
  loaded_ = rows_.size();
  rewrite({});
}

TuneStore::~TuneStore() { close_files(); }

void TuneStore::close_files() {
  if (csv_ != nullptr) std::fclose(csv_);
  if (jsonl_ != nullptr) std::fclose(jsonl_);
  csv_ = jsonl_ = nullptr;
}

std::string TuneStore::csv_path() const { return (fs::path(dir_) / "results.csv").string(); }
std::string TuneStore::jsonl_path() const { return (fs::path(dir_) / "results.jsonl").string(); }

std::optional<SweepOutcome> TuneStore::find(const SweepPoint& point) const {
  const auto it = rows_.find(point.key);
  if (it == rows_.end() || it->second.digest != point.digest) return std::nullopt;
  return it->second.outcome;
}

SweepOutcome TuneStore::append(const SweepPoint& point, const SweepOutcome& outcome) {
  return append_row(point, table_->csv_row(point, outcome), table_->json_row(point, outcome));
}

SweepOutcome TuneStore::append_row(const SweepPoint& point, const std::string& csv,
                                   const std::string& json) {
  const std::string index = std::to_string(next_order_);
  write_or_throw(jsonl_, "{\"index\": " + index + ", " + json + "\n", jsonl_path());
  write_or_throw(csv_, index + "," + csv + "\n", csv_path());
  std::vector<std::string> fields = split_csv_line(index + "," + csv);
  Row row{point.digest, csv, json, outcome_from_csv(columns_, fields), next_order_++};
  const SweepOutcome read_back = row.outcome;
  rows_[point.key] = std::move(row);
  return read_back;
}

void TuneStore::finalize(const std::vector<std::string>& keys) { rewrite(keys); }

// Both files afresh beside the old ones, renamed over them (JSON Lines first,
// as the rows are appended).
void TuneStore::rewrite(const std::vector<std::string>& keys) {
  close_files();
  std::vector<const Row*> order;
  std::map<std::string, bool> placed;
  for (const std::string& key : keys) {
    const auto it = rows_.find(key);
    if (it != rows_.end() && !placed[key]) {
      order.push_back(&it->second);
      placed[key] = true;
    }
  }
  std::vector<const Row*> rest;
  for (const auto& [key, row] : rows_) {
    if (!placed[key]) rest.push_back(&row);
  }
  std::sort(rest.begin(), rest.end(),
            [](const Row* a, const Row* b) { return a->order < b->order; });
  order.insert(order.end(), rest.begin(), rest.end());
  std::string csv = header_ + "\n", jsonl;
  for (std::size_t i = 0; i < order.size(); ++i) {
    csv += std::to_string(i) + "," + order[i]->csv + "\n";
    jsonl += "{\"index\": " + std::to_string(i) + ", " + order[i]->json + "\n";
  }
  row_files::replace_files({{jsonl_path(), jsonl}, {csv_path(), csv}});
  csv_ = open_or_throw(csv_path(), "ab");
  jsonl_ = open_or_throw(jsonl_path(), "ab");
}

}  // namespace ffteleop
