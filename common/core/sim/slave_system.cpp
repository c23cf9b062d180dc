#include "common/core/sim/slave_system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ffteleop {

namespace {

CommandFilterParams effective_filter(const Scenario& scenario, const Controller& controller) {
  CommandFilterParams params = scenario.command_filter;
  if (!controller.uses_command_filter()) params.mode = CommandFilterMode::kExact;
  return params;
}

bool same_command(const ForceCommand& a, const ForceCommand& b) {
  return a.force_n == b.force_n && a.force_dot_nps == b.force_dot_nps &&
         a.force_ddot_nps2 == b.force_ddot_nps2 && a.phase == b.phase;
}

// RK4's element-wise passes (SlaveSystem::step). Plain loops over arrays
// that do not overlap, so the compiler vectorizes them; with AVX2 (chosen at
// run time) four lanes, else SSE2's two: the same operations either way.
#define FFTELEOP_RK4_CLONES __attribute__((target_clones("avx2", "default")))

FFTELEOP_RK4_CLONES void rk4_probe(int n, const double* __restrict y, double h,
                                   const double* __restrict k, double* __restrict probe) {
  for (int i = 0; i < n; ++i) probe[i] = y[i] + h * k[i];
}

// probe = y + h k2; sum = k1 + 2 k2.
FFTELEOP_RK4_CLONES void rk4_probe_start_sum(int n, const double* __restrict y, double h,
                                             const double* __restrict k2, double* __restrict probe,
                                             const double* __restrict k1, double* __restrict sum) {
  for (int i = 0; i < n; ++i) {
    probe[i] = y[i] + h * k2[i];
    sum[i] = k1[i] + 2.0 * k2[i];
  }
}

// probe = y + h k3; sum += 2 k3.
FFTELEOP_RK4_CLONES void rk4_probe_add_sum(int n, const double* __restrict y, double h,
                                           const double* __restrict k3, double* __restrict probe,
                                           double* __restrict sum) {
  for (int i = 0; i < n; ++i) {
    probe[i] = y[i] + h * k3[i];
    sum[i] = sum[i] + 2.0 * k3[i];
  }
}

// y += h/6 (sum + k4).
FFTELEOP_RK4_CLONES void rk4_finish(int n, double* __restrict y, double sixth,
                                    const double* __restrict sum, const double* __restrict k4) {
  for (int i = 0; i < n; ++i) y[i] = y[i] + sixth * (sum[i] + k4[i]);
}

}  // namespace

SlaveSystem::SlaveSystem(const Scenario& scenario, std::unique_ptr<Controller> controller)
    : scenario_(scenario),
      controller_(std::move(controller)),
      plant_(scenario.plant),
      environment_(scenario.environment),
      filter_(effective_filter(scenario, *controller_), controller_->force_scale()),
      n_continuous_(controller_->state_size()),
      n_discrete_(controller_->discrete_state_size()),
      n_controller_(n_continuous_ + n_discrete_),
      held_(controller_->has_direct_feedthrough() || n_discrete_ > 0),
      last_dt_s_(scenario.simulation.step_s) {
  if (controller_->diagnostic_specs().size() > static_cast<std::size_t>(kMaxDiagnostics)) {
    throw std::invalid_argument("a controller declares more than kMaxDiagnostics diagnostics");
  }
  const int n = kControllerOffset + n_controller_;
  state_ = Eigen::VectorXd::Zero(n);
  ws_.k1 = ws_.k2 = ws_.k3 = ws_.k4 = ws_.probe = ws_.k_sum = Eigen::VectorXd::Zero(n);
  ws_.discrete_next = Eigen::VectorXd::Zero(n_discrete_);
  ws_.controller = controller_->make_workspace();
  reset();
}

bool is_finite(const SlaveOutput& o) {
  return std::isfinite(o.position_m) && std::isfinite(o.velocity_mps) &&
         std::isfinite(o.acceleration_mps2) && std::isfinite(o.measured_force_n) &&
         std::isfinite(o.control_force_n) && std::isfinite(o.control_force_dot_nps) &&
         std::isfinite(o.desired.force_n) && std::isfinite(o.desired.force_dot_nps) &&
         std::isfinite(o.desired.force_ddot_nps2);
}

bool SlaveSystem::is_finite() const {
  return std::isfinite(state_[kPosition]) && std::isfinite(state_[kVelocity]);
}

void SlaveSystem::reset() {
  state_.setZero();
  const PlantState initial = plant_.initial_state();
  state_[kPosition] = initial.position_m;
  state_[kVelocity] = initial.velocity_mps;
  controller_->initial_state(state_.tail(n_controller_));
  applied_force_n_ = 0.0;
  t_s_ = 0.0;
  ws_.k1_valid = false;
}

ControlInput SlaveSystem::control_input(const Eigen::VectorXd& y,
                                        const ForceCommand& command) const {
  ControlInput in;
  in.position_m = y[kPosition];
  in.velocity_mps = y[kVelocity];
  in.measured_force_n = environment_.force_n(in.position_m, in.velocity_mps);
  in.desired = filter_.reference({y[kFilterForce], y[kFilterForceDot]}, command);
  return in;
}

double SlaveSystem::held_force_n(const ForceCommand& command, double dt_s) {
  const ControlInput in = control_input(state_, command);
  const double requested =
      controller_->control_force_n(controller_state(state_), in, ws_.controller.get());
  const double max_change = scenario_.actuator.max_abs_force_rate_nps * dt_s;
  return std::clamp(requested, applied_force_n_ - max_change, applied_force_n_ + max_change);
}

double SlaveSystem::derivative(const Eigen::VectorXd& y, const ForceCommand& command,
                               const double* held_force_n, Eigen::VectorXd& y_dot) {
  return derivative(y, control_input(y, command), held_force_n, y_dot);
}

double SlaveSystem::derivative(const Eigen::VectorXd& y, const ControlInput& in,
                               const double* held_force_n, Eigen::VectorXd& y_dot) {
  const auto xc = controller_state(y);
  const double fc = held_force_n != nullptr
                        ? *held_force_n
                        : controller_->control_force_n(xc, in, ws_.controller.get());
  y_dot[kPosition] = in.velocity_mps;
  y_dot[kVelocity] = plant_.acceleration_mps2(in.velocity_mps, in.measured_force_n, fc);
  // The filter's derivative is (Ḟd, F̈d) of the reference `in` already holds
  // (CommandFilter::derivative); exact mode holds no state.
  const bool filtered = !filter_.is_exact();
  y_dot[kFilterForce] = filtered ? in.desired.force_dot_nps : 0.0;
  y_dot[kFilterForceDot] = filtered ? in.desired.force_ddot_nps2 : 0.0;
  if (n_discrete_ > 0) y_dot.tail(n_discrete_).setZero();  // held over the step
  return controller_->derivative(xc, in, y_dot.segment(kControllerOffset, n_continuous_),
                                 ws_.controller.get());
}

SlaveOutput SlaveSystem::output(const ForceCommand& command) {
  const ControlInput in = control_input(state_, command);
  SlaveOutput out;
  out.position_m = in.position_m;
  out.velocity_mps = in.velocity_mps;
  out.measured_force_n = in.measured_force_n;
  out.desired = in.desired;
  if (held_) {
    out.control_force_n = held_force_n(command, last_dt_s_);
    const double max_rate = scenario_.actuator.max_abs_force_rate_nps;
    out.control_force_dot_nps =
        std::clamp(derivative(state_, in, &out.control_force_n, ws_.k1), -max_rate, max_rate);
    ws_.k1_valid = false;  // k1 depends on the step's dt through the held force
  } else {
    out.control_force_n =
        controller_->control_force_n(controller_state(state_), in, ws_.controller.get());
    out.control_force_dot_nps = derivative(state_, in, nullptr, ws_.k1);
    ws_.k1_valid = true;
    ws_.k1_command = command;
  }
  out.acceleration_mps2 =
      plant_.acceleration_mps2(in.velocity_mps, in.measured_force_n, out.control_force_n);
  return out;
}

std::span<const double> SlaveSystem::diagnostics(const ForceCommand& command) {
  const std::size_t n = controller_->diagnostic_specs().size();
  const std::span<double> out(ws_.diagnostics.data(), n);
  if (n > 0) {
    controller_->diagnostics(controller_state(state_), control_input(state_, command), out,
                             ws_.controller.get());
  }
  return out;
}

void SlaveSystem::step(const ForceCommand& command, double dt_s) {
  double held = 0.0;
  const double* held_force = nullptr;
  if (held_) {
    held = held_force_n(command, dt_s);
    held_force = &held;
  }
  if (n_discrete_ > 0) {  // from the state and input at the step's start
    controller_->update(t_s_, dt_s, controller_state(state_), control_input(state_, command),
                        ws_.discrete_next, ws_.controller.get());
  }
  if (!ws_.k1_valid || !same_command(command, ws_.k1_command)) {
    derivative(state_, command, held_force, ws_.k1);
  }
  // y + h/6 (k1 + 2 k2 + 2 k3 + k4), the sum taken left to right as the
  // stages come (the same operations in the same order as the one-line form).
  const int n = static_cast<int>(state_.size());
  const double half = 0.5 * dt_s;
  rk4_probe(n, state_.data(), half, ws_.k1.data(), ws_.probe.data());
  derivative(ws_.probe, command, held_force, ws_.k2);
  rk4_probe_start_sum(n, state_.data(), half, ws_.k2.data(), ws_.probe.data(), ws_.k1.data(),
                      ws_.k_sum.data());
  derivative(ws_.probe, command, held_force, ws_.k3);
  rk4_probe_add_sum(n, state_.data(), dt_s, ws_.k3.data(), ws_.probe.data(), ws_.k_sum.data());
  derivative(ws_.probe, command, held_force, ws_.k4);
  rk4_finish(n, state_.data(), dt_s / 6.0, ws_.k_sum.data(), ws_.k4.data());
  if (n_discrete_ > 0) state_.tail(n_discrete_) = ws_.discrete_next;
  if (n_controller_ > 0) controller_->project(state_.tail(n_controller_));
  if (held_) applied_force_n_ = held;
  last_dt_s_ = dt_s;
  t_s_ += dt_s;
  ws_.k1_valid = false;
}

}  // namespace ffteleop
