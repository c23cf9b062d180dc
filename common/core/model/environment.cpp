#include "common/core/model/environment.hpp"

namespace ffteleop {

EnvironmentRegion Environment::region(double position_m) const {
  if (position_m < 0.0) return EnvironmentRegion::kFreeBeforeTissue;
  if (position_m < p_.tissue_depth_m) return EnvironmentRegion::kTissue;
  if (position_m < p_.wall_position_m) return EnvironmentRegion::kAir;
  return EnvironmentRegion::kWall;
}

double Environment::stiffness_n_per_m(double position_m) const {
  switch (region(position_m)) {
    case EnvironmentRegion::kTissue: {
      const double depth_ratio = position_m / p_.tissue_depth_m;
      return p_.tissue_stiffness_base_n_per_m +
             p_.tissue_stiffness_quadratic_n_per_m * depth_ratio * depth_ratio;
    }
    case EnvironmentRegion::kWall:
      return p_.wall_stiffness_n_per_m;
    default:
      return 0.0;
  }
}

double Environment::force_n(double position_m, double velocity_mps) const {
  switch (region(position_m)) {
    case EnvironmentRegion::kTissue:
      return stiffness_n_per_m(position_m) * position_m +
             p_.tissue_damping_n_s_per_m * velocity_mps;
    case EnvironmentRegion::kWall: {
      // On the penetration, so the force is continuous at contact (§7 #2).
      const double force = p_.wall_stiffness_n_per_m * (position_m - p_.wall_position_m) +
                           p_.wall_damping_n_s_per_m * velocity_mps;
      return force > 0.0 ? force : 0.0;  // a wall can push, never pull
    }
    default:
      return 0.0;
  }
}

}  // namespace ffteleop
