// Baseline A, direct force application (paper eq. 3): Fc(t) = Ks·Fh(t − T).
// No inner loop and no state; the actuator's rate limit on this feed-through
// signal is applied per step by SlaveSystem.
#pragma once

#include "common/core/control/controller.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

class DirectForceController final : public Controller {
 public:
  DirectForceController(const DirectForceParams& params, const ActuatorParams& actuator)
      : p_(params), actuator_(actuator) {}

  ControllerKind kind() const override { return ControllerKind::kDirect; }
  double force_scale() const override { return p_.force_scale; }
  bool uses_command_filter() const override { return false; }
  int state_size() const override { return 0; }
  void initial_state(StateRef) const override {}
  double control_force_n(const ConstStateRef& state, const ControlInput& in) const override;
  double derivative(const ConstStateRef& state, const ControlInput& in,
                    StateRef state_dot) const override;
  ControllerDiagnostics diagnostics(const ConstStateRef&, const ControlInput&) const override {
    return {};
  }

 private:
  DirectForceParams p_;
  ActuatorParams actuator_;
};

}  // namespace ffteleop
