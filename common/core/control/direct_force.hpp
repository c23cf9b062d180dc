// Baseline A, direct force application (paper eq. 3): Fc(t) = Ks·Fh(t − T).
// No inner loop and no state: the force feeds through from the input, so
// SlaveSystem holds it over each step and applies the actuator's rate limit.
#pragma once

#include "common/core/control/controller.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

class DirectForceController final : public Controller {
 public:
  DirectForceController(const DirectForceParams& params, const ActuatorParams& actuator)
      : p_(params), actuator_(actuator) {}

  double force_scale() const override { return p_.force_scale; }
  bool uses_command_filter() const override { return false; }
  bool has_direct_feedthrough() const override { return true; }
  int state_size() const override { return 0; }
  void initial_state(StateRef) const override {}
  double control_force_n(const ConstStateRef& state, const ControlInput& in,
                         ControllerWorkspace* ws) const override;
  double derivative(const ConstStateRef& state, const ControlInput& in, StateRef state_dot,
                    ControllerWorkspace* ws) const override;

 private:
  DirectForceParams p_;
  ActuatorParams actuator_;
};

}  // namespace ffteleop
