// One interface for the slave's three inner-loop controllers (paper §II-B, §III).
// A controller is a continuous-time system in the spirit of a Drake System: it
// owns no state, only declares its size; the caller (the offline simulator or
// the live slave, through SlaveSystem) holds the state and integrates
// `derivative`. So the same math runs in virtual and in real time.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string_view>

#include "common/core/model/command_filter.hpp"

namespace ffteleop {

enum class ControllerKind { kDirect, kBackstepping, kTuning };

std::string_view controller_name(ControllerKind kind);  // "direct", "backstepping", "tuning"
std::optional<ControllerKind> parse_controller_name(std::string_view name);

// What the controller sees at one instant: the slave's own sensors (no delay)
// and the desired force from the command filter.
struct ControlInput {
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double measured_force_n = 0.0;  // Fm
  ForceReference desired;         // Fd, Ḟd, F̈d
};

// Internal signals worth recording (zero where a controller has no such signal).
struct ControllerDiagnostics {
  double s = 0.0;  // auxiliary error (5)
  double z = 0.0;  // virtual control error (19)
  double alpha_n = 0.0;
  double p_hat = 0.0;
  double w_eps_norm = 0.0;
  double w_alpha_norm = 0.0;
};

using StateVector = Eigen::VectorXd;
using StateRef = Eigen::Ref<Eigen::VectorXd>;
using ConstStateRef = Eigen::Ref<const Eigen::VectorXd>;

class Controller {
 public:
  virtual ~Controller() = default;

  virtual ControllerKind kind() const = 0;
  std::string_view name() const { return controller_name(kind()); }
  // Ks: the scale applied to the operator's force to make the desired force.
  virtual double force_scale() const = 0;
  // Whether Fd comes through the command filter (false: Ks × the received Fh).
  virtual bool uses_command_filter() const = 0;

  virtual int state_size() const = 0;
  virtual void initial_state(StateRef state) const = 0;
  // Fc at this state and input, within the actuator's force limit.
  virtual double control_force_n(const ConstStateRef& state, const ControlInput& in) const = 0;
  // Writes d/dt of the state; returns Ḟc.
  virtual double derivative(const ConstStateRef& state, const ControlInput& in,
                            StateRef state_dot) const = 0;
  // Restores invariants after an integration step (parameter bounds, limits).
  virtual void project(StateRef /*state*/) const {}
  virtual ControllerDiagnostics diagnostics(const ConstStateRef& state,
                                            const ControlInput& in) const = 0;
};

}  // namespace ffteleop
