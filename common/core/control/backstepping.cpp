#include "common/core/control/backstepping.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

BacksteppingController::BacksteppingController(const BacksteppingParams& params,
                                               const ActuatorParams& actuator, UpdateLaw law)
    : p_(params),
      actuator_(actuator),
      law_(law),
      lattice_eps_(params.rbf_eps),
      lattice_alpha_(params.rbf_alpha),
      share_position_axis_(lattice_alpha_.same_axis(0, lattice_eps_, 0)) {}

std::unique_ptr<ControllerWorkspace> BacksteppingController::make_workspace() const {
  auto ws = std::make_unique<Workspace>();
  ws->features_eps = lattice_eps_.make_features();
  ws->features_alpha = lattice_alpha_.make_features();
  return ws;
}

void BacksteppingController::initial_state(StateRef state) const {
  state.setZero();  // Fc(0) = 0, ŵε(0) = ŵα(0) = 0
  state[kPHatIndex] = p_.p_hat_initial;
}

double BacksteppingController::control_force_n(const ConstStateRef& state, const ControlInput&,
                                               ControllerWorkspace*) const {
  return state[kForceIndex];
}

double BacksteppingController::projection(double p_hat, double update) const {
  if ((p_hat >= p_.p_max && update > 0.0) || (p_hat <= p_.p_min && update < 0.0)) return 0.0;
  return update;
}

double BacksteppingController::limit_force_rate(double force_n, double force_dot_nps) const {
  const double rate = std::clamp(force_dot_nps, -actuator_.max_abs_force_rate_nps,
                                 actuator_.max_abs_force_rate_nps);
  if ((force_n >= actuator_.max_abs_force_n && rate > 0.0) ||
      (force_n <= -actuator_.max_abs_force_n && rate < 0.0)) {
    return 0.0;
  }
  return rate;
}

BacksteppingTerms BacksteppingController::evaluate(const ConstStateRef& state,
                                                   const ControlInput& in, StateRef* state_dot,
                                                   const std::optional<TrueRates>& truth,
                                                   Workspace& ws) const {
  const int n_eps = eps_size();
  const int n_alpha = alpha_size();
  const double fc = state[kForceIndex];
  const double p_hat = state[kPHatIndex];
  const auto w_eps = state.segment(kWeightsEpsIndex, n_eps);
  const auto w_alpha = state.segment(weights_alpha_index(), n_alpha);

  const double lambda = p_.lambda;
  const double fm = in.measured_force_n;
  const double fd = in.desired.force_n;
  const double fd_dot = in.desired.force_dot_nps;
  const double fd_ddot = in.desired.force_ddot_nps2;

  BacksteppingTerms t;
  const double eps = fm - fd;            // (4)
  t.s = lambda * eps + in.velocity_mps;  // (5)

  lattice_eps_.evaluate({in.position_m, fd, t.s}, ws.features_eps);
  if (share_position_axis_) {
    lattice_alpha_.evaluate_values_sharing({in.position_m, in.velocity_mps, fc}, ws.features_alpha,
                                           0, ws.features_eps);
  } else {
    lattice_alpha_.evaluate_values({in.position_m, in.velocity_mps, fc}, ws.features_alpha);
  }

  const RbfContraction eps_net = lattice_eps_.contract(ws.features_eps, w_eps);
  const double phi_w_eps = eps_net.value;                                     // φε ŵε
  const double dx_w_eps = eps_net.gradient[0];                                // ∂φε/∂x ŵε
  const double dfd_w_eps = eps_net.gradient[1];                               // ∂φε/∂Fd ŵε
  const double ds_w_eps = eps_net.gradient[2];                                // ∂φε/∂s ŵε
  const double phi_w_alpha = lattice_alpha_.dot(ws.features_alpha, w_alpha);  // φα ŵα ≈ Ḟm (16)

  const double force_excess = -fm + fc;                                   // (−Fm + Fc)
  const double first_stage = -phi_w_eps + lambda * fd_dot - p_.g1 * t.s;  // in (20), (21)
  t.alpha_n = fm + first_stage / p_hat;                                   // (20)
  t.z_n = fc - t.alpha_n;                                                 // (19)
  t.s_hat_dot = -lambda * fd_dot + phi_w_eps + p_hat * force_excess;      // (22)

  const double s_gain = ds_w_eps + p_.g1;  // (∂φε/∂s ŵε + G1)
  // The z-coupling the tuning functions add in (23) and (25); zero for baseline B.
  const double coupling = law_ == UpdateLaw::kTuningFunctions ? s_gain * t.z_n / p_hat : 0.0;
  const double tau_p = t.s * force_excess;  // τp = s(−Fm + Fc), from (37)–(40)
  t.p_hat_dot = p_.beta_p * projection(p_hat, force_excess * coupling + tau_p);  // (25)

  // φε ŵ̇ε without forming ŵ̇ε: ŵ̇ε = βε(φεᵀ(coupling + s) − νε ŵε)   (23), (24)
  const double phi_w_eps_dot =
      p_.beta_eps *
      (lattice_eps_.phi_squared_norm(ws.features_eps) * (coupling + t.s) - p_.nu_eps * phi_w_eps);

  const double fm_dot_estimate = truth ? truth->measured_force_dot_nps : phi_w_alpha;
  const double s_dot_estimate = truth ? truth->s_dot : t.s_hat_dot;
  t.alpha_hat_dot = fm_dot_estimate - t.p_hat_dot * first_stage / (p_hat * p_hat) +
                    (-phi_w_eps_dot - (dx_w_eps * in.velocity_mps + dfd_w_eps * fd_dot) +
                     lambda * fd_ddot - s_gain * s_dot_estimate) /
                        p_hat;                                   // (21)
  t.fc_dot_nps = t.alpha_hat_dot - t.s * p_hat - p_.g2 * t.z_n;  // (17)

  if (state_dot != nullptr) {
    StateRef& dot = *state_dot;
    dot[kForceIndex] = limit_force_rate(fc, t.fc_dot_nps);  // (18)
    dot[kPHatIndex] = t.p_hat_dot;
    lattice_eps_.scaled_phi_minus(ws.features_eps, p_.beta_eps * (coupling + t.s),
                                  p_.beta_eps * p_.nu_eps, w_eps,
                                  dot.segment(kWeightsEpsIndex, n_eps));  // (23)
    lattice_alpha_.scaled_phi_minus(ws.features_alpha, -p_.beta_alpha * t.z_n,
                                    p_.beta_alpha * p_.nu_alpha, w_alpha,
                                    dot.segment(weights_alpha_index(), n_alpha));  // (29)
  }
  return t;
}

double BacksteppingController::derivative(const ConstStateRef& state, const ControlInput& in,
                                          StateRef state_dot, ControllerWorkspace* ws) const {
  evaluate(state, in, &state_dot, std::nullopt, static_cast<Workspace&>(*ws));
  return state_dot[kForceIndex];
}

void BacksteppingController::project(StateRef state) const {
  // A fast projection can step p̂ past its bounds within one step: clip it.
  state[kPHatIndex] = std::clamp(state[kPHatIndex], p_.p_min, p_.p_max);
  state[kForceIndex] =
      std::clamp(state[kForceIndex], -actuator_.max_abs_force_n, actuator_.max_abs_force_n);
}

namespace {

constexpr DiagnosticSpec kDiagnostics[] = {
    {"s_mps", "m/s"},  // auxiliary error (5)
    {"z_n", "N"},      // virtual control error (19)
    {"alpha_n", "N"},  // virtual control (20)
    {"p_hat", "1/kg"}, {"w_eps_norm", ""}, {"w_alpha_norm", ""},
};

}  // namespace

std::span<const DiagnosticSpec> BacksteppingController::diagnostic_specs() const {
  return kDiagnostics;
}

void BacksteppingController::diagnostics(const ConstStateRef& state, const ControlInput& in,
                                         std::span<double> out, ControllerWorkspace* ws) const {
  const BacksteppingTerms t =
      evaluate(state, in, nullptr, std::nullopt, static_cast<Workspace&>(*ws));
  out[0] = t.s;
  out[1] = t.z_n;
  out[2] = t.alpha_n;
  out[3] = state[kPHatIndex];
  out[4] = state.segment(kWeightsEpsIndex, eps_size()).norm();
  out[5] = state.segment(weights_alpha_index(), alpha_size()).norm();
}

}  // namespace ffteleop
