#include "lab/sweep/sweep_merge.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/edge/config/scenario_io.hpp"
#include "ffteleop/version.hpp"
#include "lab/sweep/sweep_results.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MergeError(path.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool same_folder(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace

MergedSweep merge_shards(const std::string& out, const std::vector<std::string>& dirs) {
  MergedSweep merged;
  if (dirs.empty()) throw MergeError("no shard folders given (ffteleop sweep --merge OUT DIR...)");
  for (const std::string& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw MergeError(dir + ": no such folder");
    const fs::path manifest = fs::path(dir) / kShardManifestFile;
    if (!fs::exists(manifest, ec)) {
      throw MergeError(dir + ": no " + kShardManifestFile +
                       ": not a shard folder (one that `ffteleop sweep FILE --shard K/N` wrote)");
    }
    if (same_folder(dir, out)) throw MergeError(dir + ": is OUT itself; merge into another folder");
    merged.shards.push_back({dir, parse_manifest(read_text(manifest), manifest.string())});
  }
  check_shard_set(merged.shards);
  std::sort(merged.shards.begin(), merged.shards.end(),
            [](const ShardFolder& a, const ShardFolder& b) {
              return a.manifest.shard.k < b.manifest.shard.k;
            });
  {
    std::error_code ec;
    if (fs::exists(fs::path(out) / kShardManifestFile, ec)) {
      throw MergeError(out + ": holds a " + kShardManifestFile +
                       " (a shard folder); merge into another folder");
    }
  }

  const ShardFolder& first = merged.shards.front();
  const ShardManifest& m = first.manifest;
  if (m.version != kVersion) {
    throw MergeError(first.dir + ": made by ffteleop " + m.version + ", this is " + kVersion +
                     " (a point's digest covers the version: merge with the same ffteleop)");
  }
  const fs::path copy = fs::path(first.dir) / "experiment.pbtxt";
  try {
    merged.experiment = load_experiment(copy.string());
  } catch (const ConfigError& e) {
    throw MergeError(first.dir + ": its experiment.pbtxt: " + e.what());
  }
  merged.experiment.name = m.experiment;  // the copy's file name is not the original's
  if (m.idealized) mark_idealized(merged.experiment);
  const std::vector<SweepPoint>& points = merged.experiment.points;
  if (points.size() != m.points || experiment_digest(points) != m.experiment_digest) {
    throw MergeError(copy.string() + ": gives " + std::to_string(points.size()) +
                     " points (digest " + experiment_digest(points) + "), but " +
                     kShardManifestFile + " says " + std::to_string(m.points) + " (digest " +
                     m.experiment_digest + "): the copy was changed after the shard ran");
  }

  const std::string header = SweepTable(merged.experiment).csv_header();
  std::vector<StoredRow> rows;
  rows.reserve(points.size());
  for (const ShardFolder& shard : merged.shards) {
    StoredResults stored = read_stored_results(shard.dir, header);
    if (!stored.header_matches) {
      throw MergeError(shard.dir + ": results.csv is missing or has another header than the " +
                       "experiment's (not written by this ffteleop for this experiment)");
    }
    std::vector<StoredRowId> ids;
    ids.reserve(stored.rows.size());
    for (const StoredRow& row : stored.rows) ids.push_back({row.index, row.key, row.digest});
    check_shard_rows(shard, points, ids);
    for (StoredRow& row : stored.rows) rows.push_back(std::move(row));
  }

  // Every check passed: now OUT.
  fs::create_directories(out);
  fs::copy_file(copy, fs::path(out) / "experiment.pbtxt", fs::copy_options::overwrite_existing);
  write_sweep_results(out, header, rows);
  merged.rows = rows.size();
  return merged;
}

}  // namespace ffteleop
