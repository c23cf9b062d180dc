// The search of `ffteleop tune` (docs/tuning.md §5): an NLopt global
// derivative-free stage from the base point, then local searches from the
// best distinct points it found, in [0, 1] coordinates. Pure: the
// evaluations go through a TrialEvaluator and the local searches' lanes
// through a LaneRunner, both given by the caller (the command's edge runs
// lanes on threads and evaluates them in lockstep, tune_run.hpp); nothing
// here does I/O or starts a thread.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "lab/tune/tune_model.hpp"

namespace ffteleop::tune {

class TrialEvaluator {
 public:
  virtual ~TrialEvaluator() = default;
  // The search value of `u` (one coordinate per parameter, in [0, 1]),
  // asked by search lane `lane`. Blocking. Throws nlopt::forced_stop to
  // end the search (interrupted, or failed: the evaluator knows why).
  virtual double evaluate(std::size_t lane, const std::vector<double>& u) = 0;
  // Lane `lane` asks nothing more (its search ended).
  virtual void lane_done(std::size_t lane) = 0;
};

// Runs body(0) ... body(lanes - 1), each to its end, and returns when all
// have (concurrently or one after another; a body never throws).
using LaneRunner =
    std::function<void(std::size_t lanes, const std::function<void(std::size_t)>& body)>;

// Every algorithm name `global` and `local` may take (besides "none").
const std::vector<std::string>& global_algorithms();
const std::vector<std::string>& local_algorithms();

struct LaneSummary {
  std::string algorithm;
  std::vector<double> start;  // [0, 1] coordinates
  std::vector<double> best;
  double best_value = 0.0;
  int evaluations = 0;
  std::string result;  // NLopt's stop reason, e.g. "XTOL_REACHED", "MAXEVAL_REACHED"
};

struct SearchSummary {
  // The global stage's lanes (lane 0 asks the base point first).
  std::vector<LaneSummary> global;
  std::vector<LaneSummary> local;
  bool stopped = false;  // a forced stop (interrupt or failure)
};

// The stages' budgets after --max-evaluations: the global stage's (the base
// point included) and each local search's.
struct Budget {
  int global = 0;
  int local_each = 0;
};
Budget budget(const SearchSettings& s, std::size_t starts);

// Minimum max-norm distance in [0, 1] coordinates between two local starts.
inline constexpr double kStartSeparation = 0.05;

SearchSummary run_search(const SearchSettings& settings, const std::vector<double>& base_u,
                         TrialEvaluator& evaluator, const LaneRunner& lanes);

}  // namespace ffteleop::tune
