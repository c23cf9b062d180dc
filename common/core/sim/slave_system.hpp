// The slave site as one system: command filter + controller + robot (eq. 1) +
// environment, integrated together by fixed-step RK4 (docs/model.md §7 #10)
// with the received command held over the step. The offline simulator and the
// live slave both step this class, so they agree.
//
// In the MuJoCo spirit the model (scenario, plant, environment, filter, the
// controller) is fixed at construction and everything that changes while
// stepping is explicit data allocated once: the state vector and a
// SlaveWorkspace (RK4 stages, the controller's own workspace, diagnostics).
// Stepping never allocates.
#pragma once

#include <array>
#include <memory>
#include <span>

#include "common/core/control/controller.hpp"
#include "common/core/model/command_filter.hpp"
#include "common/core/model/environment.hpp"
#include "common/core/model/plant.hpp"
#include "common/core/model/samples.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// Everything observable at the slave at one instant.
struct SlaveOutput {
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
  double measured_force_n = 0.0;       // Fm
  double control_force_n = 0.0;        // Fc, as applied
  double control_force_dot_nps = 0.0;  // Ḟc
  ForceReference desired;              // Fd, Ḟd, F̈d
};

// Every field finite: what may reach the actuator and the wire.
bool is_finite(const SlaveOutput& out);

// The most diagnostics a controller may declare (recordings hold them inline).
inline constexpr int kMaxDiagnostics = 16;

// Everything SlaveSystem writes while stepping besides the state, allocated
// once at construction.
struct SlaveWorkspace {
  Eigen::VectorXd k1, k2, k3, k4, probe;  // RK4 stages
  Eigen::VectorXd k_sum;                  // k1 + 2 k2 + 2 k3, as the stages come
  Eigen::VectorXd discrete_next;          // a discrete controller's next state
  std::array<double, kMaxDiagnostics> diagnostics{};
  std::unique_ptr<ControllerWorkspace> controller;
  // output() evaluates ẏ at the current state; that is step()'s first stage
  // when the state and command are unchanged, so it records for which command
  // k1 holds. step(), reset() and mutable_state() clear it.
  bool k1_valid = false;
  ForceCommand k1_command;
};

class SlaveSystem {
 public:
  SlaveSystem(const Scenario& scenario, std::unique_ptr<Controller> controller);

  void reset();
  // The output now, with the command received (fills the workspace's k1).
  SlaveOutput output(const ForceCommand& command);
  void step(const ForceCommand& command, double dt_s);
  // The controller's declared diagnostics now (one per diagnostic_specs()).
  std::span<const double> diagnostics(const ForceCommand& command);
  std::span<const DiagnosticSpec> diagnostic_specs() const {
    return controller_->diagnostic_specs();
  }

  // The sensors and desired force the controller sees now.
  ControlInput control_input(const ForceCommand& command) const {
    return control_input(state_, command);
  }

  // State layout: [x, ẋ, filter Fd, filter Ḟd, controller continuous state...,
  // controller discrete state...]. Exposed (as a Drake Context is) so tests
  // can set up and inspect any instant.
  static constexpr int kPosition = 0;
  static constexpr int kVelocity = 1;
  static constexpr int kFilterForce = 2;
  static constexpr int kFilterForceDot = 3;
  static constexpr int kControllerOffset = 4;
  const Eigen::VectorXd& state() const { return state_; }
  Eigen::VectorXd& mutable_state() {
    ws_.k1_valid = false;
    return state_;
  }
  double time_s() const { return t_s_; }  // since reset()

  const Controller& controller() const { return *controller_; }
  const Environment& environment() const { return environment_; }
  // Every state feeds x and ẋ within a step, so checking them suffices.
  bool is_finite() const;

 private:
  ControlInput control_input(const Eigen::VectorXd& y, const ForceCommand& command) const;
  Eigen::Ref<const Eigen::VectorXd> controller_state(const Eigen::VectorXd& y) const {
    return y.tail(n_controller_);
  }
  // The force a held controller (feed-through or discrete) applies over the
  // next step: computed once at the step's start, rate-limited.
  double held_force_n(const ForceCommand& command, double dt_s);
  // Writes ẏ and returns Ḟc; `held_force_n` replaces the controller's Fc when set.
  double derivative(const Eigen::VectorXd& y, const ForceCommand& command,
                    const double* held_force_n, Eigen::VectorXd& y_dot);
  // The same, with the control input at (y, command) already computed.
  double derivative(const Eigen::VectorXd& y, const ControlInput& in, const double* held_force_n,
                    Eigen::VectorXd& y_dot);

  Scenario scenario_;
  std::unique_ptr<Controller> controller_;
  Plant plant_;
  Environment environment_;
  CommandFilter filter_;
  int n_continuous_;  // controller continuous state
  int n_discrete_;    // controller discrete state
  int n_controller_;  // both
  bool held_;         // Fc computed once per step: feed-through or discrete
  double last_dt_s_;
  double t_s_ = 0.0;
  double applied_force_n_ = 0.0;  // the last step's force (held controllers only)
  Eigen::VectorXd state_;
  SlaveWorkspace ws_;
};

}  // namespace ffteleop
