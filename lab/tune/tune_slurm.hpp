// `ffteleop tune FILE --slurm` (docs/cluster.md §5): each round of new runs
// handed to a Slurm array of the sweep's own script (deploy/slurm/sweep.sbatch).
//
// Round R's points go to OUT/rounds/RRRR/points.pbtxt: the tune file without
// its tune section, with the points as an explicit `point` list
// (idl/experiment.proto), which `ffteleop sweep` resolves to the tune's own
// keys and digests. `sbatch --array=0-(N-1) SCRIPT points.pbtxt
// OUT/rounds/RRRR` runs it as N shards (OUT/rounds/RRRR/shard-K), waited for
// with squeue; the rows
// the shards stored go to the tune's store unchanged, so the tune takes the
// path a local run takes (the objective reads every run back from its row).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "lab/sweep/experiment.hpp"
#include "lab/sweep/sweep_results.hpp"
#include "lab/tune/tune_spec.hpp"

namespace ffteleop {

struct TuneSlurmSettings {
  std::string out_dir;               // the tune's OUT
  std::string file;                  // the tune file
  std::size_t tasks = 8;             // array tasks per round, at most (fewer for fewer points)
  std::vector<std::string> options;  // more sbatch options (-p PART, -c CPUS, --time ...)
  std::string sbatch = "sbatch";     // the programs
  std::string squeue = "squeue";
  std::string script;  // deploy/slurm/sweep.sbatch
  std::string bin;     // FFTELEOP_BIN of the tasks: the tune's own ffteleop
};

// The script beside this ffteleop (BIN/../../deploy/slurm/sweep.sbatch, the
// repository's), or "" when there is none.
std::string default_sweep_script(const std::string& bin);

// A round's row as a shard stored it.
using SlurmRowSink =
    std::function<void(const SweepPoint&, const std::string& csv, const std::string& json)>;

// Runs `pending` (with `explicit_points`, the same points as tune_explicit_point
// gives them) as round `round` on the array, then hands each point's row to
// `sink`, in the order of `pending`. Returns false when interrupted (SIGINT
// or SIGTERM while waiting; the job goes on). Throws std::runtime_error naming the round folder,
// the Slurm job, each failed task with its shard folder and log, and how to resume (the same
// command: finished shards and stored runs are kept).
bool run_slurm_round(const TuneSlurmSettings& settings, const TuneExperiment& tune,
                     std::size_t round, const std::vector<const SweepPoint*>& pending,
                     const std::vector<ExplicitPoint>& explicit_points, const SlurmRowSink& sink);

}  // namespace ffteleop
