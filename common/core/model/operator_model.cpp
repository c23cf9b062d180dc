#include "common/core/model/operator_model.hpp"

namespace ffteleop {

void OperatorModel::update_phase(OperatorState& state, const OperatorPerception& seen) const {
  if (state.phase == OperatorPhase::kMove && seen.position_m >= p_.contact_position_m) {
    state.phase = OperatorPhase::kPush;
  }
}

double OperatorModel::lag_input_n(const OperatorState& state, double velocity_error_mps) const {
  if (state.phase == OperatorPhase::kPush) return p_.push_force_n;  // eq. 30
  return p_.proportional_gain_n_s_per_m * velocity_error_mps +
         p_.integral_gain_n_per_m * state.velocity_error_integral_m;
}

OperatorOutput OperatorModel::output(const OperatorState& state,
                                     const OperatorPerception& seen) const {
  const double velocity_error = p_.desired_velocity_mps - seen.velocity_mps;
  const double input = lag_input_n(state, velocity_error);
  // d/dt of the lag input: kp·ė_v + ki·e_v in MOVE (v_des constant), 0 in PUSH.
  const double input_dot = state.phase == OperatorPhase::kPush
                               ? 0.0
                               : -p_.proportional_gain_n_s_per_m * seen.acceleration_mps2 +
                                     p_.integral_gain_n_per_m * velocity_error;
  OperatorOutput out;
  out.force_n = state.force_n;
  out.force_dot_nps = p_.lag_rad_per_s * (input - state.force_n);
  out.force_ddot_nps2 = p_.lag_rad_per_s * (input_dot - out.force_dot_nps);
  out.phase = state.phase;
  return out;
}

void OperatorModel::step(OperatorState& state, const OperatorPerception& seen, double dt_s) const {
  const double velocity_error = p_.desired_velocity_mps - seen.velocity_mps;
  const double lag = p_.lag_rad_per_s;
  // State (I, F): İ = e_v (MOVE only), Ḟ = lag·(u(I) − F).
  const bool integrating = state.phase == OperatorPhase::kMove;
  auto derivative = [&](double integral, double force, double& d_integral, double& d_force) {
    OperatorState probe = state;
    probe.velocity_error_integral_m = integral;
    d_integral = integrating ? velocity_error : 0.0;
    d_force = lag * (lag_input_n(probe, velocity_error) - force);
  };
  const double i0 = state.velocity_error_integral_m;
  const double f0 = state.force_n;
  double di1, df1, di2, df2, di3, df3, di4, df4;
  derivative(i0, f0, di1, df1);
  derivative(i0 + 0.5 * dt_s * di1, f0 + 0.5 * dt_s * df1, di2, df2);
  derivative(i0 + 0.5 * dt_s * di2, f0 + 0.5 * dt_s * df2, di3, df3);
  derivative(i0 + dt_s * di3, f0 + dt_s * df3, di4, df4);
  state.velocity_error_integral_m = i0 + dt_s / 6.0 * (di1 + 2.0 * di2 + 2.0 * di3 + di4);
  state.force_n = f0 + dt_s / 6.0 * (df1 + 2.0 * df2 + 2.0 * df3 + df4);
}

}  // namespace ffteleop
