#include "common/core/sim/slave_system.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

namespace {

CommandFilterParams effective_filter(const Scenario& scenario, const Controller& controller) {
  CommandFilterParams params = scenario.command_filter;
  if (!controller.uses_command_filter()) params.mode = CommandFilterMode::kExact;
  return params;
}

}  // namespace

SlaveSystem::SlaveSystem(const Scenario& scenario, std::unique_ptr<Controller> controller)
    : scenario_(scenario),
      controller_(std::move(controller)),
      plant_(scenario.plant),
      environment_(scenario.environment),
      filter_(effective_filter(scenario, *controller_), controller_->force_scale()),
      feedthrough_(controller_->state_size() == 0),
      last_dt_s_(scenario.simulation.step_s) {
  const int n = kControllerOffset + controller_->state_size();
  state_ = Eigen::VectorXd::Zero(n);
  k1_ = k2_ = k3_ = k4_ = probe_ = Eigen::VectorXd::Zero(n);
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
  controller_->initial_state(state_.tail(controller_->state_size()));
  applied_force_n_ = 0.0;
  k1_cached_ = false;
}

namespace {

bool same_command(const ForceCommand& a, const ForceCommand& b) {
  return a.force_n == b.force_n && a.force_dot_nps == b.force_dot_nps &&
         a.force_ddot_nps2 == b.force_ddot_nps2 && a.phase == b.phase;
}

}  // namespace

ControlInput SlaveSystem::control_input(const Eigen::VectorXd& y,
                                        const ForceCommand& command) const {
  ControlInput in;
  in.position_m = y[kPosition];
  in.velocity_mps = y[kVelocity];
  in.measured_force_n = environment_.force_n(in.position_m, in.velocity_mps);
  in.desired = filter_.reference({y[kFilterForce], y[kFilterForceDot]}, command);
  return in;
}

double SlaveSystem::feedthrough_force_n(const ForceCommand& command, double dt_s) const {
  const ControlInput in = control_input(state_, command);
  const double requested = controller_->control_force_n(state_.tail(controller_->state_size()), in);
  const double max_change = scenario_.actuator.max_abs_force_rate_nps * dt_s;
  return std::clamp(requested, applied_force_n_ - max_change, applied_force_n_ + max_change);
}

double SlaveSystem::force_at(const Eigen::VectorXd& y, const ControlInput& in,
                             const double* held_force_n) const {
  if (held_force_n != nullptr) return *held_force_n;
  return controller_->control_force_n(y.tail(controller_->state_size()), in);
}

double SlaveSystem::derivative(const Eigen::VectorXd& y, const ForceCommand& command,
                               const double* held_force_n, Eigen::VectorXd& y_dot) const {
  const ControlInput in = control_input(y, command);
  const double fc = force_at(y, in, held_force_n);
  y_dot[kPosition] = in.velocity_mps;
  y_dot[kVelocity] = plant_.acceleration_mps2(in.velocity_mps, in.measured_force_n, fc);
  const CommandFilterState filter_dot =
      filter_.derivative({y[kFilterForce], y[kFilterForceDot]}, command);
  y_dot[kFilterForce] = filter_dot.force_n;
  y_dot[kFilterForceDot] = filter_dot.force_dot_nps;
  const int n = controller_->state_size();
  return controller_->derivative(y.tail(n), in, y_dot.tail(n));
}

SlaveOutput SlaveSystem::output(const ForceCommand& command) const {
  const ControlInput in = control_input(state_, command);
  const int n = controller_->state_size();
  SlaveOutput out;
  out.position_m = in.position_m;
  out.velocity_mps = in.velocity_mps;
  out.measured_force_n = in.measured_force_n;
  out.desired = in.desired;
  if (feedthrough_) {
    out.control_force_n = feedthrough_force_n(command, last_dt_s_);
    const double max_rate = scenario_.actuator.max_abs_force_rate_nps;
    out.control_force_dot_nps =
        std::clamp(derivative(state_, command, &out.control_force_n, k1_), -max_rate, max_rate);
  } else {
    out.control_force_n = controller_->control_force_n(state_.tail(n), in);
    out.control_force_dot_nps = derivative(state_, command, nullptr, k1_);
    k1_cached_ = true;
    k1_command_ = command;
  }
  out.acceleration_mps2 =
      plant_.acceleration_mps2(in.velocity_mps, in.measured_force_n, out.control_force_n);
  return out;
}

ControllerDiagnostics SlaveSystem::diagnostics(const ForceCommand& command) const {
  const int n = controller_->state_size();
  return controller_->diagnostics(state_.tail(n), control_input(state_, command));
}

void SlaveSystem::step(const ForceCommand& command, double dt_s) {
  double held = 0.0;
  const double* held_force = nullptr;
  if (feedthrough_) {
    held = feedthrough_force_n(command, dt_s);
    held_force = &held;
  }
  if (feedthrough_ || !k1_cached_ || !same_command(command, k1_command_)) {
    derivative(state_, command, held_force, k1_);
  }
  probe_ = state_ + 0.5 * dt_s * k1_;
  derivative(probe_, command, held_force, k2_);
  probe_ = state_ + 0.5 * dt_s * k2_;
  derivative(probe_, command, held_force, k3_);
  probe_ = state_ + dt_s * k3_;
  derivative(probe_, command, held_force, k4_);
  state_ += dt_s / 6.0 * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  const int n = controller_->state_size();
  if (n > 0) controller_->project(state_.tail(n));
  if (feedthrough_) applied_force_n_ = held;
  last_dt_s_ = dt_s;
  k1_cached_ = false;
}

}  // namespace ffteleop
