// One interface for the slave's inner-loop controllers (paper §II-B, §III;
// docs/architecture.md, "Registries"). A controller is a system in the spirit of
// a Drake System: it owns no state and no scratch, only declares their sizes;
// the caller (the offline simulator or the live slave, through SlaveSystem)
// holds the state and a workspace the controller made once, and passes both in.
// So the same math runs in virtual and in real time, and stepping never allocates.
//
// A controller's state is [continuous (state_size) | discrete (discrete_state_size)]:
//   continuous part  d/dt by `derivative`, integrated by SlaveSystem's RK4;
//   discrete part    replaced once per control step by `update` (sample and hold).
// The registered controllers are listed in controller_registry.cpp only.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <string_view>

#include "common/core/model/command_filter.hpp"

namespace ffteleop {

// What the controller sees at one instant: the slave's own sensors (no delay)
// and the desired force from the command filter.
struct ControlInput {
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double measured_force_n = 0.0;  // Fm
  ForceReference desired;         // Fd, Ḟd, F̈d
};

// One internal signal a controller declares for traces and recordings; `name`
// is the trace CSV column (docs/interfaces.md "Results").
struct DiagnosticSpec {
  std::string_view name;  // e.g. "s_mps"
  std::string_view unit;  // e.g. "m/s"; "" if dimensionless
};

// A controller's preallocated scratch (features, intermediate vectors). Made by
// make_workspace() once; the controller casts it back to its own type.
class ControllerWorkspace {
 public:
  virtual ~ControllerWorkspace() = default;
};

using StateVector = Eigen::VectorXd;
using StateRef = Eigen::Ref<Eigen::VectorXd>;
using ConstStateRef = Eigen::Ref<const Eigen::VectorXd>;

class Controller {
 public:
  virtual ~Controller() = default;

  // Ks: the scale applied to the operator's force to make the desired force.
  virtual double force_scale() const = 0;
  // Whether Fd comes through the command filter (false: Ks × the received Fh).
  virtual bool uses_command_filter() const = 0;
  // Whether Fc depends on the input at the same instant (e.g. Fc = Fd). Such a
  // force, like a discrete controller's, is computed once per step and held.
  virtual bool has_direct_feedthrough() const = 0;

  virtual int state_size() const = 0;  // continuous
  virtual int discrete_state_size() const { return 0; }
  // Scratch for every call below; nullptr if the controller needs none.
  virtual std::unique_ptr<ControllerWorkspace> make_workspace() const { return nullptr; }

  // Writes the initial state, continuous and discrete ([continuous | discrete]).
  virtual void initial_state(StateRef state) const = 0;
  // Fc at this state and input (before the actuator's rate limit).
  virtual double control_force_n(const ConstStateRef& state, const ControlInput& in,
                                 ControllerWorkspace* ws) const = 0;
  // Writes d/dt of the continuous state (size state_size()); returns Ḟc.
  virtual double derivative(const ConstStateRef& state, const ControlInput& in,
                            StateRef continuous_dot, ControllerWorkspace* ws) const = 0;
  // Discrete controllers: the discrete state after the step [t, t + dt], from
  // the state and input at t (size discrete_state_size()).
  virtual void update(double /*t_s*/, double /*dt_s*/, const ConstStateRef& /*state*/,
                      const ControlInput& /*in*/, StateRef /*discrete_next*/,
                      ControllerWorkspace* /*ws*/) const {}
  // Restores invariants after an integration step (parameter bounds, limits).
  virtual void project(StateRef /*state*/) const {}

  // The signals this controller records, in order; empty if none.
  virtual std::span<const DiagnosticSpec> diagnostic_specs() const { return {}; }
  // Writes one value per diagnostic_specs() entry into `out`.
  virtual void diagnostics(const ConstStateRef& /*state*/, const ControlInput& /*in*/,
                           std::span<double> /*out*/, ControllerWorkspace* /*ws*/) const {}
};

}  // namespace ffteleop
