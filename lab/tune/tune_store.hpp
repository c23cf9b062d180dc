// The evaluations of a tune in OUT/results.csv and OUT/results.jsonl, in the
// sweep's row format (SweepTable, lab/sweep/sweep_results.hpp): one row per
// run, appended and flushed as each finishes, so a rerun (or a run after ^C)
// reuses every run whose key and digest match and never runs a point twice
// (docs/tuning.md §6). Unlike a sweep's store, the points are not known in
// advance: rows are kept by key.
#pragma once

#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lab/sweep/experiment.hpp"
#include "lab/sweep/sweep_results.hpp"

namespace ffteleop {

class TuneStore {
 public:
  // Reads what an earlier run left in `dir` (complete rows in both files
  // under the same header; another header: nothing is kept), rewrites both
  // files with them and reopens them for appending. Creates `dir`.
  TuneStore(const std::string& dir, const SweepTable& table);
  ~TuneStore();
  TuneStore(const TuneStore&) = delete;
  TuneStore& operator=(const TuneStore&) = delete;

  // The stored outcome of `point` (same key and digest), as read back from its row.
  std::optional<SweepOutcome> find(const SweepPoint& point) const;
  // Appends the point's rows (flushed) and returns the outcome as read back
  // from the CSV row (9 significant digits): what the objective sees, for a
  // new run as for a reused one, so that a resumed search takes the same path.
  SweepOutcome append(const SweepPoint& point, const SweepOutcome& outcome);
  // The same with the row as another store of the same table wrote it (a
  // shard of `ffteleop tune --slurm`, docs/cluster.md §5): `csv` without the
  // index column, `json` without the "index" member.
  SweepOutcome append_row(const SweepPoint& point, const std::string& csv, const std::string& json);
  std::size_t rows_loaded() const { return loaded_; }

  // Rewrites both files: the rows of `keys` in that order first (index 0, 1,
  // ...), then the other rows kept, in their stored order.
  void finalize(const std::vector<std::string>& keys);

  std::string csv_path() const;
  std::string jsonl_path() const;

 private:
  struct Row {
    std::string digest;
    std::string csv;   // without the index column
    std::string json;  // without the index member
    SweepOutcome outcome;
    std::size_t order = 0;
  };
  void rewrite(const std::vector<std::string>& keys);
  void close_files();

  std::string dir_;
  const SweepTable* table_;
  std::string header_;
  std::vector<std::string> columns_;
  std::map<std::string, Row> rows_;  // by key
  std::size_t next_order_ = 0;
  std::size_t loaded_ = 0;
  std::FILE* csv_ = nullptr;
  std::FILE* jsonl_ = nullptr;
};

// The fields of one CSV line (RFC 4180 quoting; no embedded newlines).
std::vector<std::string> split_csv_line(const std::string& line);

// A row's outcome from its CSV fields under `columns`: every metric, diverged
// and wall_time_s (empty cells: no value).
SweepOutcome outcome_from_csv(const std::vector<std::string>& columns,
                              const std::vector<std::string>& fields);

}  // namespace ffteleop
