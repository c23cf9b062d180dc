// A scripted or recorded operator force, Fh(t), as an OperatorSource
// (docs/operator-sources.md, "Force profiles"). Samples (t_s, Fh_n) with t
// strictly increasing are joined by a cubic spline, so that the command's Ḟh
// and F̈h are the spline's exact first and second derivatives:
//   * C² inside the samples: Fh and Ḟh are continuous and F̈h is continuous
//     and piecewise linear. The slave's backstepping controller takes Ḟh and
//     F̈h as they are (docs/model.md §7 #5), so a piecewise linear
//     interpolant (Ḟh a step, F̈h Dirac pulses, sent as 0) or a C¹ monotone
//     cubic (F̈h jumping at every sample) would feed it derivatives that the
//     force it is given does not have.
//   * A spline, not a monotone (Fritsch-Carlson) cubic: a recorded force
//     wiggles and overshoots as little with a C² spline at the sampling rates
//     used (1 kHz, smooth forces), and monotone cubics are only C¹.
//   * End conditions (SplineEnd): by default kClampedZero, Ḟh = 0 at the
//     first and the last sample. Before the first sample the profile holds
//     its first value and after the last its last value, with zero
//     derivatives, so clamping makes Fh and Ḟh continuous over the whole time
//     line (F̈h alone may step where the profile starts and ends).
//     kNotAKnot reproduces every cubic polynomial exactly (the cubic itself
//     satisfies the conditions, and the spline is unique), for data that stops
//     mid-motion; kNatural (F̈h = 0 at the ends) is there for comparison.
// The phase is MOVE throughout unless the samples carry one: then the phase
// of the sample at or before t (the first's before it, the last's after).
// Everything is allocated and solved at construction; output() does not
// allocate and finds its interval in O(1) while t moves forward.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>
#include <vector>

#include "common/core/model/operator_source.hpp"

namespace ffteleop {

struct ForceProfileSample {
  double t_s = 0.0;
  double force_n = 0.0;
  OperatorPhase phase = OperatorPhase::kMove;
};

enum class SplineEnd { kClampedZero, kNotAKnot, kNatural };

class ForceProfileSource final : public OperatorSource {
 public:
  // Throws std::invalid_argument (naming the sample's index) when `samples`
  // is empty, a value is not finite, or t does not strictly increase.
  explicit ForceProfileSource(std::span<const ForceProfileSample> samples,
                              SplineEnd end = SplineEnd::kClampedZero);

  void reset() override { cursor_ = 0; }
  OperatorOutput output(double t_s, const OperatorPerception& seen) override;
  void step(double, const OperatorPerception&, double) override {}

  // The profile at t_s, without the interval cursor (binary search). Same
  // values as output().
  OperatorOutput at(double t_s) const;

  // The largest |Fh|, |Ḟh| and |F̈h| anywhere on the time line (exact: F̈h
  // is piecewise linear, so its peak is at a sample; Ḟh's and Fh's are at a
  // sample or where the next derivative crosses zero inside an interval).
  // For checking a profile against the safety limits before a run.
  // sample_force_n is the largest |Fh| of the samples themselves: a spline
  // through sparse samples with corners overshoots them (force_n above it).
  struct Peaks {
    double force_n = 0.0;
    double sample_force_n = 0.0;
    double force_dot_nps = 0.0;
    double force_ddot_nps2 = 0.0;
  };
  const Peaks& peaks() const { return peaks_; }

  std::size_t size() const { return t_.size(); }
  double first_t_s() const { return t_.front(); }
  double last_t_s() const { return t_.back(); }

 private:
  // Interval i with t_[i] <= t < t_[i + 1], for first_t_s() <= t < last_t_s().
  std::size_t interval_from(std::size_t hint, double t_s) const;
  OperatorOutput evaluate(std::size_t i, double t_s) const;
  void solve(SplineEnd end);
  void find_peaks();

  std::vector<double> t_;
  std::vector<double> y_;
  std::vector<double> m_;  // the spline's second derivative at each sample
  std::vector<OperatorPhase> phase_;
  std::size_t cursor_ = 0;
  Peaks peaks_;
};

}  // namespace ffteleop
