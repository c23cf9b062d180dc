// The paper's Section V claims (docs/model.md §9) as measured ratios with a verdict.
// Pure: it compares the metrics of the controllers that play the paper's roles
// A, B, C (ControllerEntry::paper_role in the controller registry) from one
// configuration.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/metrics/metrics.hpp"

namespace ffteleop {

enum class ClaimVerdict {
  kReproduced,     // measured ratio within tolerance of the paper's figure
  kDirectionOnly,  // the improvement is there, but far smaller (or larger) than claimed
  kNotReproduced,  // no improvement, or the opposite
  kUndefined,      // a metric is missing (e.g. a run never settles)
};

std::string_view verdict_name(ClaimVerdict verdict);

struct ClaimCheck {
  std::string claim;   // e.g. "puncture overshoot, C vs A"
  std::string metric;  // the docs/model.md §8 metric compared
  std::string paper;   // the paper's figure, as a ratio C/X or a value
  double paper_value = 0.0;
  std::optional<double> measured;  // ratio C/X (or C's value for the rise time)
  std::string note;                // why undefined, or what the numbers are
  ClaimVerdict verdict = ClaimVerdict::kUndefined;
};

// One controller's metrics, by its registry name.
struct NamedMetrics {
  std::string controller;
  Metrics metrics;
};

// The metrics of the controllers of one configuration, in registry order
// (put() keeps that order whatever order the runs come in).
struct ControllerMetrics {
  std::vector<NamedMetrics> runs;

  const Metrics* find(std::string_view controller) const;
  // Adds or replaces `controller`'s metrics.
  void put(std::string_view controller, const Metrics& metrics);
  bool all_finite() const;
};

// Ratios are judged reproduced within ±kRatioTolerance of the paper's figure.
inline constexpr double kRatioTolerance = 0.1;
// "Direction only" needs C at least this much better (a 0.5 % gap is a tie).
inline constexpr double kMeaningfulImprovement = 0.05;

// The registry names playing A, B and C, as "A `direct`, B `backstepping`, ...".
std::string claim_roles_text();
// Whether `m` has the metrics of the controllers playing A, B and C.
bool has_paper_roles(const ControllerMetrics& m);
// Every claim; a claim whose role's controller has no metrics in `m` (or is not
// registered) is kUndefined with a note saying which.
std::vector<ClaimCheck> check_claims(const ControllerMetrics& m);

}  // namespace ffteleop
