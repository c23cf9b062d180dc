// The human operator on the master (docs/model.md §2, §7 #4; paper eqs. 3, 30):
//   MOVE: Fh = lag/(s + lag) · (kp·e_v + ki·∫e_v),  e_v = v_des − ẋ_seen
//   PUSH: the PI output is replaced by the constant push force (eq. 30), still
//         through the lag, once the received position reaches the wall (latched).
// The operator sees the slave's state as the master receives it (delayed).
#pragma once

#include "common/core/model/samples.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// What the operator perceives of the slave: the last received state.
struct OperatorPerception {
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
};

struct OperatorState {
  double velocity_error_integral_m = 0.0;  // ∫e_v
  double force_n = 0.0;                    // Fh, the lag filter's state
  OperatorPhase phase = OperatorPhase::kMove;
};

struct OperatorOutput {
  double force_n = 0.0;
  double force_dot_nps = 0.0;
  double force_ddot_nps2 = 0.0;
  OperatorPhase phase = OperatorPhase::kMove;
};

class OperatorModel {
 public:
  explicit OperatorModel(const OperatorParams& params) : p_(params) {}

  OperatorState initial_state() const { return {}; }

  // Latches PUSH when the perceived position reaches the contact position.
  void update_phase(OperatorState& state, const OperatorPerception& seen) const;
  // Fh and its exact first two derivatives at the current state.
  OperatorOutput output(const OperatorState& state, const OperatorPerception& seen) const;
  // Advances the filter states by dt with the perception held (RK4; the
  // system is linear with a constant input, so this is near exact).
  void step(OperatorState& state, const OperatorPerception& seen, double dt_s) const;

  const OperatorParams& params() const { return p_; }

 private:
  // The signal entering the lag filter, and its time derivative.
  double lag_input_n(const OperatorState& state, double velocity_error_mps) const;

  OperatorParams p_;
};

}  // namespace ffteleop
