// Tissue, puncture, air and a unilateral elastic wall (docs/model.md §1, §7 #1–2).
#pragma once

#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

enum class EnvironmentRegion { kFreeBeforeTissue, kTissue, kAir, kWall };

class Environment {
 public:
  explicit Environment(const EnvironmentParams& params) : p_(params) {}

  EnvironmentRegion region(double position_m) const;
  // K_t(x) in the tissue, the wall stiffness in the wall, 0 elsewhere (Fig. 3).
  double stiffness_n_per_m(double position_m) const;
  // F_env(x, ẋ) = Fm (eq. 2), the force the slave's sensor reads.
  double force_n(double position_m, double velocity_mps) const;

  const EnvironmentParams& params() const { return p_; }

 private:
  EnvironmentParams p_;
};

}  // namespace ffteleop
