// The results of a sweep: one row per point with every metric and every
// parameter, as CSV (results.csv) and JSON Lines (results.jsonl), and the
// store that keeps them across interrupted runs.
//
// Both files are appended and flushed after each point, so a crash or ^C
// loses at most the points still running; a rerun keeps each complete row
// whose key and digest match a point of the experiment and runs the rest.
#pragma once

#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/core/metrics/metrics.hpp"
#include "lab/sweep/experiment.hpp"

namespace ffteleop {

struct SweepOutcome {
  Metrics metrics;
  bool diverged = false;
  double wall_time_s = 0.0;
  // Live runs only: what the recordings measured.
  std::optional<double> forward_delay_p50_ms, backward_delay_p50_ms, round_trip_p50_ms;
  std::optional<double> safe_hold_s;
};

// Non-finite, or |ẋ| above the experiment's divergence speed at any time.
bool is_diverged(const Metrics& metrics, double divergence_speed_mps);

// The docs/model.md §8 metrics a sweep reports and plots, in column order.
const std::vector<std::string>& sweep_metric_names();

// The columns of one experiment's results and its rows. The first three
// columns are always index, key, digest.
class SweepTable {
 public:
  explicit SweepTable(const Experiment& experiment);

  std::string csv_header() const;  // without the newline
  // One row (no newline), without the leading index column / "index" member:
  // the store adds them, so that rows keep their place when the experiment
  // gains points.
  std::string csv_row(const SweepPoint& point, const SweepOutcome& outcome) const;
  std::string json_row(const SweepPoint& point, const SweepOutcome& outcome) const;

  struct Cell;  // one column's name and value

 private:
  std::vector<Cell> cells(const SweepPoint& point, const SweepOutcome& outcome) const;

  const Experiment* experiment_;
};

// results.csv and results.jsonl in a sweep's directory.
class SweepStore {
 public:
  // Reads what an earlier run left in `dir` and keeps the complete rows that
  // match one of `points` by key and digest and are in both files (a
  // different CSV header means another layout: nothing is reused); rewrites
  // both files with those and reopens them for appending. Creates `dir`.
  SweepStore(const std::string& dir, std::string csv_header, const std::vector<SweepPoint>& points);
  ~SweepStore();
  SweepStore(const SweepStore&) = delete;
  SweepStore& operator=(const SweepStore&) = delete;

  // A row for this key with this digest is already stored.
  bool finished(const SweepPoint& point) const;
  std::size_t rows_reused() const { return reused_; }
  // Rows found but not reused (changed points, points no longer swept).
  std::size_t rows_discarded() const { return discarded_; }

  void append(const SweepPoint& point, const std::string& csv_row, const std::string& json_row);

  // Rewrites both files in point order; returns how many rows they hold.
  std::size_t finalize();

  std::string csv_path() const;
  std::string jsonl_path() const;

 private:
  struct Row {
    std::string digest;
    std::string csv;   // without the index column
    std::string json;  // without the index member
  };
  void rewrite();
  void close_files();

  std::string dir_;
  std::string header_;
  std::map<std::string, std::size_t> index_of_;  // point index by key
  std::map<std::size_t, Row> rows_;              // stored rows by point index
  std::size_t reused_ = 0;
  std::size_t discarded_ = 0;
  std::FILE* csv_ = nullptr;
  std::FILE* jsonl_ = nullptr;
};

}  // namespace ffteleop
