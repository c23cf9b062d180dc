// The edge of `ffteleop tune` (docs/tuning.md §5–6): evaluations as sweep
// points through run_offline_points (lab/sweep/offline_runner.hpp), the
// store, the in-run cache, the search's lanes on threads in lockstep, and
// progress on stderr.
//
// Lockstep: each round waits until every running lane has asked for its next
// point (or ended), then evaluates the round's points together on all cores
// and answers each lane. A lane's path depends only on its own answers, and
// the rounds (numbered in lane order) do not depend on thread timing: the
// same file and seed give the same evaluations in the same order.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/core/sim/simulator.hpp"
#include "lab/tune/tune_search.hpp"
#include "lab/tune/tune_spec.hpp"
#include "lab/tune/tune_store.hpp"

namespace ffteleop {

enum class TuneStage { kGlobal, kLocal, kSensitivity };

struct TuneTrial {
  std::size_t number = 0;  // 0, 1, ... within its stage list
  TuneStage stage = TuneStage::kGlobal;
  std::size_t lane = 0;
  std::vector<double> values;  // one per parameter
  std::vector<double> units;   // [0, 1] coordinates of values
  tune::Score score;
  std::vector<tune::RunResult> runs;  // one per controller (empty if invalid)
  std::vector<std::string> keys;      // the points' keys
};

// Runs a round's new points elsewhere (ffteleop tune --slurm,
// lab/tune/tune_slurm.hpp): round number (every round counts, also one with
// nothing new, so a rerun numbers them the same), the points, the same as
// `point` entries, and where each point's stored row goes. False: interrupted.
using TuneRoundRunner = std::function<bool(
    std::size_t round, const std::vector<const SweepPoint*>&, const std::vector<ExplicitPoint>&,
    const std::function<void(const SweepPoint&, const std::string& csv,
                             const std::string& json)>&)>;

class TuneRunner : public tune::TrialEvaluator {
 public:
  TuneRunner(const TuneExperiment& tune, TuneStore& store, const SimulatorOptions& options,
             unsigned jobs);

  double evaluate(std::size_t lane, const std::vector<double>& u) override;
  void lane_done(std::size_t lane) override;
  // Runs lanes on threads while this thread evaluates their rounds.
  tune::LaneRunner lane_runner();
  void set_stage(TuneStage stage) { stage_ = stage; }
  // Rounds' new points through `runner` instead of run_offline_points.
  void set_round_runner(TuneRoundRunner runner) { round_runner_ = std::move(runner); }

  // From the calling thread, no lanes running: every vector of values at
  // once (the sensitivity points). nullopt when interrupted.
  std::optional<std::vector<TuneTrial>> evaluate_values(
      const std::vector<std::vector<double>>& values);

  const std::vector<TuneTrial>& trials() const { return trials_; }  // the search's, in order
  // The feasible search trial of the lowest value (the first of equals).
  const TuneTrial* best() const;
  std::vector<std::string> keys_in_order() const;  // every key asked, first ask first

  std::size_t runs() const { return runs_; }      // simulated now
  std::size_t reused() const { return reused_; }  // read from the store
  std::size_t cached() const { return cached_; }  // asked again in this run
  bool interrupted() const { return interrupted_; }
  void rethrow_failure() const;  // an evaluation that threw

  void progress(bool force);
  void end_progress();

 private:
  struct Request {
    std::size_t lane;
    std::vector<double> u;
    std::optional<std::vector<double>> values;  // given: used as they are (not mapped from u)
  };
  // Evaluates one round; false if interrupted.
  bool run_round(const std::vector<Request>& requests, std::vector<TuneTrial>& out);

  const TuneExperiment* tune_;
  TuneStore* store_;
  SimulatorOptions options_;
  unsigned jobs_;
  TuneStage stage_ = TuneStage::kGlobal;
  TuneRoundRunner round_runner_;
  std::size_t rounds_ = 0;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::size_t active_ = 0;
  std::map<std::size_t, std::vector<double>> requests_;
  std::map<std::size_t, std::optional<double>> answers_;  // nullopt: stop
  bool stopping_ = false;

  std::map<std::string, SweepOutcome> cache_;  // by key (the digest is the key's, in one run)
  std::vector<std::string> key_order_;
  std::vector<TuneTrial> trials_;
  std::size_t runs_ = 0, reused_ = 0, cached_ = 0;
  bool interrupted_ = false;
  std::exception_ptr failure_;

  // Progress.
  bool tty_;
  double start_s_, last_line_s_ = -1e9;
  std::size_t last_line_trials_ = 0;
};

double monotonic_seconds();

}  // namespace ffteleop
