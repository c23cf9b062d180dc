// `ffteleop sweep --merge OUT DIR...` (docs/cluster.md): the shard folders of
// one experiment made into the folder the single-machine sweep would have
// written, after checking that they are all there, from the same experiment
// and complete. The checks themselves are lab/sweep/shard.hpp.
#pragma once

#include <string>
#include <vector>

#include "lab/sweep/experiment.hpp"
#include "lab/sweep/shard.hpp"

namespace ffteleop {

// OUT/shard.json: what `ffteleop sweep FILE --shard K/N` leaves beside its results.
inline constexpr const char* kShardManifestFile = "shard.json";

struct MergedSweep {
  Experiment experiment;            // from the first shard's experiment.pbtxt
  std::vector<ShardFolder> shards;  // ordered by K
  std::size_t rows = 0;
};

// Reads each DIR/shard.json, checks the set (check_shard_set), loads the
// experiment from the copy in shard 1 and checks it gives the manifests'
// points, checks every folder's rows (check_shard_rows); only then writes
// OUT/results.csv, results.jsonl, timing.csv and experiment.pbtxt (the
// report is the caller's). Throws MergeError naming the folder and the
// problem, with nothing written to OUT, when a check fails.
MergedSweep merge_shards(const std::string& out, const std::vector<std::string>& dirs);

}  // namespace ffteleop
