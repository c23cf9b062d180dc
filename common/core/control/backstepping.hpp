// Adaptive backstepping force control (paper eqs. 4–29, docs/model.md §4–5).
// One control law, two ways to update the estimates:
//   kTuningFunctions   the paper's method C: updates (23), (25) with the z-coupling
//                      terms the second backstepping stage brings;
//   kOverParameterized baseline B (the paper's ref. [16]): each estimate updated
//                      from its first-stage function alone.
// The derivative of force is the control signal (17); Fc is its integral (18).
#pragma once

#include <optional>

#include "common/core/control/controller.hpp"
#include "common/core/control/rbf_network.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

enum class UpdateLaw { kOverParameterized, kTuningFunctions };

// Every intermediate signal of one evaluation of the control law.
struct BacksteppingTerms {
  double s = 0.0;              // (5)
  double alpha_n = 0.0;        // (20)
  double z_n = 0.0;            // (19)
  double s_hat_dot = 0.0;      // (22)
  double p_hat_dot = 0.0;      // (25) or its over-parameterized form
  double alpha_hat_dot = 0.0;  // (21)
  double fc_dot_nps = 0.0;     // (17), before actuator limits
};

// Replacements for the two estimated rates in (21), for checking (21) against a
// finite difference of (20) along a trajectory.
struct TrueRates {
  double s_dot = 0.0;                   // replaces ŝ̇ (22)
  double measured_force_dot_nps = 0.0;  // replaces φα ŵα (16)
};

class BacksteppingController final : public Controller {
 public:
  // State layout: [Fc, p̂, ŵε (size of φε), ŵα (size of φα)].
  static constexpr int kForceIndex = 0;
  static constexpr int kPHatIndex = 1;
  static constexpr int kWeightsEpsIndex = 2;

  BacksteppingController(const BacksteppingParams& params, const ActuatorParams& actuator,
                         UpdateLaw law);

  // Scratch for one evaluation: the two networks' features, allocated once.
  struct Workspace final : ControllerWorkspace {
    RbfFeatures features_eps;
    RbfFeatures features_alpha;
  };

  double force_scale() const override { return p_.force_scale; }
  bool uses_command_filter() const override { return true; }
  bool has_direct_feedthrough() const override { return false; }  // Fc is a state (18)
  int state_size() const override { return 2 + eps_size() + alpha_size(); }
  std::unique_ptr<ControllerWorkspace> make_workspace() const override;
  void initial_state(StateRef state) const override;
  double control_force_n(const ConstStateRef& state, const ControlInput& in,
                         ControllerWorkspace* ws) const override;
  double derivative(const ConstStateRef& state, const ControlInput& in, StateRef state_dot,
                    ControllerWorkspace* ws) const override;
  void project(StateRef state) const override;
  // s, z, α, p̂, |ŵε|, |ŵα|: the trace columns s_mps ... w_alpha_norm.
  std::span<const DiagnosticSpec> diagnostic_specs() const override;
  void diagnostics(const ConstStateRef& state, const ControlInput& in, std::span<double> out,
                   ControllerWorkspace* ws) const override;

  // The control law at one instant; writes the state derivative if given.
  BacksteppingTerms evaluate(const ConstStateRef& state, const ControlInput& in,
                             StateRef* state_dot, const std::optional<TrueRates>& truth,
                             Workspace& ws) const;

  int eps_size() const { return lattice_eps_.size(); }
  int alpha_size() const { return lattice_alpha_.size(); }
  int weights_alpha_index() const { return kWeightsEpsIndex + eps_size(); }
  UpdateLaw update_law() const { return law_; }

 private:
  double projection(double p_hat, double update) const;  // (27), (28)
  double limit_force_rate(double force_n, double force_dot_nps) const;

  BacksteppingParams p_;
  ActuatorParams actuator_;
  UpdateLaw law_;
  RbfLattice lattice_eps_;    // φε(x, Fd, s)
  RbfLattice lattice_alpha_;  // φα(x, ẋ, Fc)
  // Both networks' first input is x: with the same axis (the reference
  // lattices), φα's x basis is φε's, evaluated once.
  bool share_position_axis_;
};

}  // namespace ffteleop
