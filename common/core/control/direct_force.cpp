#include "common/core/control/direct_force.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

double DirectForceController::control_force_n(const ConstStateRef&, const ControlInput& in,
                                              ControllerWorkspace*) const {
  return std::clamp(in.desired.force_n, -actuator_.max_abs_force_n, actuator_.max_abs_force_n);
}

double DirectForceController::derivative(const ConstStateRef&, const ControlInput& in, StateRef,
                                         ControllerWorkspace*) const {
  const bool saturated = std::abs(in.desired.force_n) >= actuator_.max_abs_force_n;
  return saturated ? 0.0 : in.desired.force_dot_nps;
}

}  // namespace ffteleop
