// The model of `ffteleop tune` (docs/tuning.md): the parameter space, the
// objectives, constraints and penalties, the Pareto front and the
// sensitivity points. Pure: no I/O, no threads, no clocks; the search
// (tune_search.hpp) and the command's edge (tune_run.hpp) build on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/core/metrics/claims.hpp"
#include "common/core/metrics/metrics.hpp"

namespace ffteleop::tune {

enum class Scale { kLinear, kLog };

struct Param {
  std::string path;  // a scenario field by its --set path
  double from = 0.0, to = 1.0;
  Scale scale = Scale::kLinear;
  bool integer = false;
  // The controllers whose runs take the parameter; empty: all of them.
  std::vector<std::string> controllers;
  double base = 0.0;  // the base scenario's value (the value the others keep)
  std::string where;  // "file:line:column", for messages

  bool applies_to(const std::string& controller) const;
};

// weight × v, or weight × (v − target)², v the metric of one controller or of
// each (then the mean over them).
struct Term {
  std::string metric;
  std::optional<std::string> controller;
  double weight = 1.0;
  std::optional<double> target;
  std::optional<double> missing;  // v when the run has no value
};

struct Objective {
  std::string name;
  bool claims_distance = false;
  std::vector<Term> terms;
  double weight = 1.0;  // in the scalarized search value
};

struct Constraint {
  std::string metric;
  std::optional<std::string> controller;  // nullopt: each controller
  std::optional<double> max, min;
};

struct SearchSettings {
  std::string global = "GN_CRS2_LM";  // or "none"
  std::string local = "LN_BOBYQA";    // or "none"
  int starts = 4;
  std::uint64_t seed = 1;
  int global_evaluations = 200;
  // Independent global searches in lockstep (seeds seed, seed + 1, ...)
  // sharing global_evaluations: with one new run per evaluation, set it to
  // the number of cores to keep them busy in the global stage.
  int global_lanes = 1;
  int local_evaluations = 100;
  double tolerance = 1e-4;
  std::optional<int> max_evaluations;  // --max-evaluations: a cap on all of them
};

struct TuneSpec {
  std::vector<Param> params;
  std::vector<Objective> objectives;  // one or two
  std::vector<Constraint> constraints;
  SearchSettings search;
  std::vector<std::string> controllers;  // the experiment's, in its order
};

// The penalties (docs/tuning.md §4).
inline constexpr double kMissingTermPenalty = 1e3;   // × |weight|, a metric a run has not
inline constexpr double kMissingClaimPenalty = 1.0;  // a claim ratio that does not exist
inline constexpr double kInfeasiblePenalty = 1e6;    // × (1 + violations)
inline constexpr double kInvalidPenalty = 1e9;       // the parameters break a scenario rule
inline constexpr double kMaxViolation = 1e3;  // one constraint's violation is clamped to this

// ---- The space: each parameter maps [0, 1] onto [from, to].

// u in [0, 1] (clamped) -> the value: linear, or geometric for kLog; then
// rounded to an integer, or to 10 significant digits (so that a value reads
// back exactly from a key and near-equal points share their runs).
double to_value(const Param& p, double u);
// The inverse, clamped to [0, 1].
double to_unit(const Param& p, double value);
std::vector<double> to_values(const std::vector<Param>& params, const std::vector<double>& u);
std::vector<double> to_units(const std::vector<Param>& params, const std::vector<double>& values);
// Rounds to 10 significant digits (integers unchanged).
double round_significant(double value);

// ---- Metrics by name.

// Every metric name a term or constraint may use (docs/model.md §8 and the
// sweep's extra columns), in Metrics' order.
const std::vector<std::string>& metric_names();
bool is_metric_name(const std::string& name);
// The value of `name` in `m`; nullopt if the run has none (or it is not finite).
std::optional<double> metric_value(const Metrics& m, const std::string& name);

// ---- Scores.

// One claim's distance from the paper's figure (docs/tuning.md §3).
struct ClaimDistance {
  std::string claim;
  double distance = 0.0;
  bool missing = false;  // the measured ratio does not exist: the penalty
};
// The nine distances, from check_claims() of `m` (which must hold the
// controllers playing A, B and C).
std::vector<ClaimDistance> claim_distances(const ControllerMetrics& m);
double claims_distance(const ControllerMetrics& m);

// One evaluation's runs: the metrics of each controller and whether it
// diverged (in the order of TuneSpec::controllers).
struct RunResult {
  std::string controller;
  Metrics metrics;
  bool diverged = false;
};

struct Score {
  std::vector<double> objectives;  // f₁ (, f₂), without penalties
  double value = 0.0;              // what the search minimizes (penalties included)
  bool feasible = true;
  bool valid = true;       // false: the parameters break a scenario rule; nothing ran
  double violation = 0.0;  // Σ of the constraint violations and diverged runs
  std::string why;         // for an infeasible point: what it broke
};

double term_value(const Term& term, const std::vector<RunResult>& runs);
double objective_value(const Objective& objective, const std::vector<RunResult>& runs);
// The objectives, the constraints (divergence always) and the penalized value.
Score score(const TuneSpec& spec, const std::vector<RunResult>& runs);
// An evaluation whose parameters the scenario refuses (apply_overrides).
Score invalid_score(const TuneSpec& spec, const std::string& why);

// ---- The report's analyses.

// Indices of the non-dominated points (both coordinates minimized), sorted by
// the first coordinate, then the second; of equal points only the first.
std::vector<std::size_t> pareto_front(const std::vector<std::vector<double>>& points);

struct SensitivityPoint {
  std::size_t param = 0;
  double factor = 1.0;  // 0.9 or 1.1
  double value = 0.0;   // best × factor, clamped to [from, to] (and rounded)
  bool clamped = false;
  std::vector<double> values;  // every parameter: the best's, this one changed
};
// Each parameter at 0.9 and 1.1 times its best value, the others at theirs.
std::vector<SensitivityPoint> sensitivity_points(const std::vector<Param>& params,
                                                 const std::vector<double>& best);

// Starting points of the local stage: indices into `values` (ascending
// search value, earlier first on ties) at least `min_distance` apart in the
// max norm of `units`; at most `count`.
std::vector<std::size_t> distinct_best(const std::vector<std::vector<double>>& units,
                                       const std::vector<double>& values, std::size_t count,
                                       double min_distance);

}  // namespace ffteleop::tune
