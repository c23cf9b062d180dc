// A sweep split over the machines of a cluster (docs/cluster.md): which points
// shard K of N runs, the manifest it leaves beside its results, and the checks
// `ffteleop sweep --merge` makes before it writes anything. Pure: no files,
// no clocks; the command (lab/commands/sweep_command.cpp) and the merge
// (lab/sweep/sweep_merge.hpp) do the reading and writing.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "lab/sweep/experiment.hpp"

namespace ffteleop {

inline constexpr std::size_t kMaxShards = 10000;

// Shard K of N, 1 <= K <= N <= kMaxShards.
struct ShardSpec {
  std::size_t k = 1;
  std::size_t n = 1;
};

// "K/N" (decimal, e.g. "3/8"). Throws ConfigError "--shard K/N: ..." naming
// what is wrong.
ShardSpec parse_shard_spec(const std::string& text);
std::string shard_text(ShardSpec shard);  // "K/N"

// The rule (docs/cluster.md §1): point `index` belongs to shard K of N when
// index % N == K - 1. Every point is in exactly one shard; adjacent points
// (the controllers of one axis combination) go to different shards.
bool in_shard(std::size_t index, ShardSpec shard);
// Shard K's points of an experiment's `points` (in order: points[i].index == i).
std::vector<const SweepPoint*> shard_points(const std::vector<SweepPoint>& points, ShardSpec shard);

// 16 hex digits over the points' indices, keys and digests in order (FNV-1a,
// as the point digests). A point's digest covers its resolved scenario, specs,
// controller and the program version, so two runs of the same points (same
// file, --passivity, --idealized, version) have the same experiment digest.
std::string points_digest(const std::vector<const SweepPoint*>& points);
std::string experiment_digest(const std::vector<SweepPoint>& points);

// OUT/shard.json of `ffteleop sweep FILE --shard K/N --out OUT`.
struct ShardManifest {
  std::string experiment;  // Experiment::name
  ShardSpec shard;
  std::string mode = "offline";  // "offline" or "live"
  bool idealized = false;        // --idealized (its own digests)
  std::string version;           // the ffteleop that ran it
  std::string file;              // the experiment file as given
  std::string command;           // the command line of the shard
  std::size_t points = 0;        // of the whole experiment
  std::string experiment_digest;
  std::size_t shard_points = 0;  // of this shard
  std::string shard_digest;      // points_digest() of this shard's points
};

// The manifest as JSON, one member a line, ending in a newline.
std::string manifest_json(const ShardManifest& manifest);
// Throws MergeError "<where>: ..." when `text` is not a manifest (bad JSON,
// a member missing or of the wrong type, K/N out of range).
ShardManifest parse_manifest(const std::string& text, const std::string& where);

// A refused merge: the message names the folder and what is wrong.
class MergeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ShardFolder {
  std::string dir;
  ShardManifest manifest;
};

// The set as a whole: every folder from the same experiment (name, digest,
// number of points), with the same N, mode and --idealized; each K of 1..N
// exactly once. Throws MergeError naming the folder(s) and the problem
// (the first folder is the reference the others are compared with).
void check_shard_set(const std::vector<ShardFolder>& shards);

// A row as a shard folder stores it (lab/sweep/sweep_results.hpp).
struct StoredRowId {
  std::size_t index = 0;  // the row's index column
  std::string key;
  std::string digest;
};

// One folder's rows against its share of `points`: every point of the share
// present once with the point's digest, and nothing else. Throws MergeError
// "<dir>: ..." (a point missing, a stale digest, a row of another shard's
// point or of no point), with the command that completes the shard in the
// message when rows are missing or stale.
void check_shard_rows(const ShardFolder& shard, const std::vector<SweepPoint>& points,
                      const std::vector<StoredRowId>& rows);

}  // namespace ffteleop
