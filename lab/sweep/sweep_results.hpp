// The results of a sweep: one row per point with every metric and every
// parameter, as CSV (results.csv) and JSON Lines (results.jsonl), and the
// store that keeps them across interrupted runs.
//
// Both files are appended and flushed after each point, so a crash or ^C
// loses at most the points still running; a rerun keeps each complete row
// whose key and digest match a point of the experiment and runs the rest.
//
// The rows hold only what the point's configuration decides, so the same
// points give the same bytes on any machine, in any order and in any split
// over machines (docs/cluster.md); how long each point took is kept apart,
// in timing.csv.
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
  // The point's run time: timing.csv only, never a row (docs/cluster.md).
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

// A stored row: its index, key and digest, its CSV line without the index
// column and its JSON line without the "index" member; the point's run time
// from timing.csv when it is known.
struct StoredRow {
  std::size_t index = 0;
  std::string key;
  std::string digest;
  std::string csv;
  std::string json;
  std::optional<double> wall_time_s;
};

// What a sweep folder holds, read only (for `ffteleop sweep --merge`): the
// complete rows that are in both files with the same key and digest, in
// index order. header_matches is false (and rows empty) when results.csv is
// missing or has another header than `csv_header`.
struct StoredResults {
  bool header_matches = false;
  std::vector<StoredRow> rows;
};
StoredResults read_stored_results(const std::string& dir, const std::string& csv_header);

// Writes results.csv, results.jsonl and timing.csv of `rows` (in index order)
// into `dir`, each beside its final name and renamed over it, exactly as a
// SweepStore of the same rows leaves them.
void write_sweep_results(const std::string& dir, const std::string& csv_header,
                         const std::vector<StoredRow>& rows);

// results.csv, results.jsonl and timing.csv (index,key,digest,wall_time_s) in
// a sweep's directory.
class SweepStore {
 public:
  // Reads what an earlier run left in `dir` and keeps the complete rows that
  // match one of `points` by key and digest and are in both files (a
  // different CSV header means another layout: nothing is reused); rewrites
  // the files with those and reopens them for appending. Creates `dir`.
  SweepStore(const std::string& dir, std::string csv_header, const std::vector<SweepPoint>& points);
  // The same for some of an experiment's points (a shard, docs/cluster.md):
  // rows of other points are dropped.
  SweepStore(const std::string& dir, std::string csv_header,
             const std::vector<const SweepPoint*>& points);
  ~SweepStore();
  SweepStore(const SweepStore&) = delete;
  SweepStore& operator=(const SweepStore&) = delete;

  // A row for this key with this digest is already stored.
  bool finished(const SweepPoint& point) const;
  std::size_t rows_reused() const { return reused_; }
  // Rows found but not reused (changed points, points no longer swept).
  std::size_t rows_discarded() const { return discarded_; }

  // `wall_time_s`: the point's run time, for timing.csv (empty when not given).
  void append(const SweepPoint& point, const std::string& csv_row, const std::string& json_row,
              std::optional<double> wall_time_s = std::nullopt);

  // Rewrites the files in point order; returns how many rows they hold.
  std::size_t finalize();

  std::string csv_path() const;
  std::string jsonl_path() const;
  std::string timing_path() const;

 private:
  void rewrite();
  void close_files();

  std::string dir_;
  std::string header_;
  std::map<std::size_t, StoredRow> rows_;  // stored rows by point index
  std::size_t reused_ = 0;
  std::size_t discarded_ = 0;
  std::FILE* csv_ = nullptr;
  std::FILE* jsonl_ = nullptr;
  std::FILE* timing_ = nullptr;
};

}  // namespace ffteleop
