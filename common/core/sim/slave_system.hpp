// The slave site as one continuous-time system: command filter + controller +
// robot (eq. 1) + environment, integrated together by fixed-step RK4
// (docs/model.md §7 #10) with the received command held over the step. The
// offline simulator and the live slave both step this class, so they agree.
#pragma once

#include <memory>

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

class SlaveSystem {
 public:
  SlaveSystem(const Scenario& scenario, std::unique_ptr<Controller> controller);

  void reset();
  SlaveOutput output(const ForceCommand& command) const;
  void step(const ForceCommand& command, double dt_s);
  ControllerDiagnostics diagnostics(const ForceCommand& command) const;

  // The sensors and desired force the controller sees now.
  ControlInput control_input(const ForceCommand& command) const {
    return control_input(state_, command);
  }

  // State layout: [x, ẋ, filter Fd, filter Ḟd, controller state...]. Exposed
  // (as a Drake Context is) so tests can set up and inspect any instant.
  static constexpr int kPosition = 0;
  static constexpr int kVelocity = 1;
  static constexpr int kFilterForce = 2;
  static constexpr int kFilterForceDot = 3;
  static constexpr int kControllerOffset = 4;
  const Eigen::VectorXd& state() const { return state_; }
  Eigen::VectorXd& mutable_state() {
    k1_cached_ = false;
    return state_;
  }

  const Controller& controller() const { return *controller_; }
  const Environment& environment() const { return environment_; }
  // Every state feeds x and ẋ within a step, so checking them suffices.
  bool is_finite() const;

 private:
  ControlInput control_input(const Eigen::VectorXd& y, const ForceCommand& command) const;
  // Force a feed-through controller applies over the next step, rate-limited.
  double feedthrough_force_n(const ForceCommand& command, double dt_s) const;
  // Writes ẏ and returns Ḟc; `held_force_n` replaces the controller's Fc when set.
  double derivative(const Eigen::VectorXd& y, const ForceCommand& command,
                    const double* held_force_n, Eigen::VectorXd& y_dot) const;
  double force_at(const Eigen::VectorXd& y, const ControlInput& in,
                  const double* held_force_n) const;

  Scenario scenario_;
  std::unique_ptr<Controller> controller_;
  Plant plant_;
  Environment environment_;
  CommandFilter filter_;
  bool feedthrough_;  // a stateless controller (direct force)
  double last_dt_s_;
  double applied_force_n_ = 0.0;  // the last step's force (feed-through only)
  Eigen::VectorXd state_;
  // RK4 stages, allocated once. output() already evaluates ẏ at the current
  // state, which is step()'s first stage for the same command: it is kept.
  mutable Eigen::VectorXd k1_;
  Eigen::VectorXd k2_, k3_, k4_, probe_;
  mutable bool k1_cached_ = false;
  mutable ForceCommand k1_command_;
};

}  // namespace ffteleop
