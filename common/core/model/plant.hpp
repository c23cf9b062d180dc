// The 1-DOF slave robot (paper eq. 1): M ẍ = −Dr ẋ − F_env + Fc.
#pragma once

#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

struct PlantState {
  double position_m = 0.0;
  double velocity_mps = 0.0;
};

class Plant {
 public:
  explicit Plant(const PlantParams& params) : p_(params) {}

  double acceleration_mps2(double velocity_mps, double environment_force_n,
                           double control_force_n) const {
    return (-p_.damping_n_s_per_m * velocity_mps - environment_force_n + control_force_n) /
           p_.mass_kg;
  }
  PlantState initial_state() const { return {p_.initial_position_m, p_.initial_velocity_mps}; }
  const PlantParams& params() const { return p_; }

 private:
  PlantParams p_;
};

}  // namespace ffteleop
