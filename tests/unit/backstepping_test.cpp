#include "common/core/control/backstepping.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/sim/slave_system.hpp"

namespace ffteleop {
namespace {

// A scenario in the tissue with adaptation fast enough that every term of (21)
// is far from zero: weights start random, p̂ moves.
Scenario tissue_scenario() {
  Scenario s;
  s.plant.initial_position_m = 0.002;
  s.plant.initial_velocity_mps = 0.001;
  s.backstepping.beta_eps = 1e3;
  s.backstepping.beta_alpha = 1e3;
  s.backstepping.beta_p = 1e6;
  return s;
}

void randomize_weights(SlaveSystem& slave, const BacksteppingController& c, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-2e-3, 2e-3);
  Eigen::VectorXd& y = slave.mutable_state();
  const int base = SlaveSystem::kControllerOffset;
  for (int i = 0; i < c.eps_size() + c.alpha_size(); ++i) {
    y[base + BacksteppingController::kWeightsEpsIndex + i] = u(rng);
  }
  y[base + BacksteppingController::kForceIndex] = 0.001;
  y[SlaveSystem::kFilterForce] = 0.002;
  y[SlaveSystem::kFilterForceDot] = 0.001;
}

struct Sample {
  double alpha = 0.0;
  double alpha_hat_dot_true_rates = 0.0;
  double alpha_hat_dot_estimated = 0.0;
};

// Along a trajectory stepped with a constant command (so every input is smooth),
// α of (20) and α̂̇ of (21) with the true ṡ and Ḟm in place of ŝ̇ and φαŵα.
std::vector<Sample> trajectory(UpdateLaw law, double h, int steps) {
  const Scenario scenario = tissue_scenario();
  const BacksteppingController probe(scenario.backstepping, scenario.actuator, law);
  const std::unique_ptr<ControllerWorkspace> probe_ws = probe.make_workspace();
  auto& ws = static_cast<BacksteppingController::Workspace&>(*probe_ws);
  SlaveSystem slave(scenario, std::make_unique<BacksteppingController>(scenario.backstepping,
                                                                       scenario.actuator, law));
  randomize_weights(slave, probe, 11);
  ForceCommand command;
  command.force_n = 0.002;
  const EnvironmentParams& env = scenario.environment;
  const double lambda = scenario.backstepping.lambda;
  std::vector<Sample> out;
  for (int k = 0; k < steps; ++k) {
    const int n = probe.state_size();
    const auto controller_state = slave.state().tail(n);
    const ControlInput in = slave.control_input(command);
    const SlaveOutput o = slave.output(command);
    // Ḟm in the tissue: d/dt[K_t(x)·x + Dm ẋ], K_t' = 2q x / depth².
    const double x = in.position_m, v = in.velocity_mps, a = o.acceleration_mps2;
    const double k_t =
        env.tissue_stiffness_base_n_per_m +
        env.tissue_stiffness_quadratic_n_per_m * x * x / (env.tissue_depth_m * env.tissue_depth_m);
    const double dk_dx = 2.0 * env.tissue_stiffness_quadratic_n_per_m * x /
                         (env.tissue_depth_m * env.tissue_depth_m);
    const double fm_dot = (dk_dx * x + k_t) * v + env.tissue_damping_n_s_per_m * a;
    TrueRates truth;
    truth.measured_force_dot_nps = fm_dot;
    truth.s_dot = lambda * (fm_dot - in.desired.force_dot_nps) + a;  // from (5)
    Sample sample;
    sample.alpha = probe.evaluate(controller_state, in, nullptr, std::nullopt, ws).alpha_n;
    sample.alpha_hat_dot_true_rates =
        probe.evaluate(controller_state, in, nullptr, truth, ws).alpha_hat_dot;
    sample.alpha_hat_dot_estimated =
        probe.evaluate(controller_state, in, nullptr, std::nullopt, ws).alpha_hat_dot;
    out.push_back(sample);
    EXPECT_LT(x, env.tissue_depth_m) << "left the tissue; the test needs smooth Fm";
    slave.step(command, h);
  }
  return out;
}

void expect_alpha_dot_matches_finite_difference(UpdateLaw law) {
  const double h = 1e-5;
  const std::vector<Sample> s = trajectory(law, h, 3000);
  double worst = 0.0, scale = 0.0, estimate_gap = 0.0;
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
    const double fd = (s[k + 1].alpha - s[k - 1].alpha) / (2.0 * h);
    worst = std::max(worst, std::abs(fd - s[k].alpha_hat_dot_true_rates));
    scale = std::max(scale, std::abs(fd));
    estimate_gap = std::max(estimate_gap, std::abs(fd - s[k].alpha_hat_dot_estimated));
  }
  ASSERT_GT(scale, 1e-4);
  EXPECT_LT(worst / scale, 1e-5) << "max |FD − α̂̇| " << worst << ", max |α̇| " << scale;
  // The check has teeth: with the estimated rates (22), (16) the match is far worse.
  EXPECT_GT(estimate_gap / scale, 1e-3);
}

TEST(Backstepping, AlphaHatDotMatchesFiniteDifferenceOfAlphaWithTuningFunctions) {
  expect_alpha_dot_matches_finite_difference(UpdateLaw::kTuningFunctions);
}

TEST(Backstepping, AlphaHatDotMatchesFiniteDifferenceOfAlphaOverParameterized) {
  expect_alpha_dot_matches_finite_difference(UpdateLaw::kOverParameterized);
}

TEST(Backstepping, ProjectionKeepsPHatWithinItsBounds) {
  Scenario scenario;
  scenario.backstepping.beta_p = 1e9;  // would leave [1, 5] in one step unprojected
  for (const char* kind : {"backstepping", "tuning"}) {
    SlaveSystem slave(scenario, make_controller(kind, scenario));
    ForceCommand command;
    double lowest = 1e9, highest = -1e9;
    for (int k = 0; k < 20000; ++k) {
      command.force_n = 0.004 * std::sin(0.002 * k);  // drives s both ways
      slave.step(command, 0.001);
      const double p_hat =
          slave.state()[SlaveSystem::kControllerOffset + BacksteppingController::kPHatIndex];
      lowest = std::min(lowest, p_hat);
      highest = std::max(highest, p_hat);
    }
    EXPECT_GE(lowest, scenario.backstepping.p_min);
    EXPECT_LE(highest, scenario.backstepping.p_max);
    EXPECT_GT(highest - lowest, 0.5) << "p̂ should have moved to exercise the projection";
  }
}

TEST(Backstepping, ProjectionOperatorStopsOnlyOutwardUpdates) {
  Scenario scenario;
  const BacksteppingController c(scenario.backstepping, scenario.actuator,
                                 UpdateLaw::kTuningFunctions);
  Eigen::VectorXd y(c.state_size());
  c.initial_state(y);
  y[BacksteppingController::kPHatIndex] = scenario.backstepping.p_max + 1.0;
  c.project(y);
  EXPECT_EQ(y[BacksteppingController::kPHatIndex], scenario.backstepping.p_max);
}

TEST(Backstepping, ForceRateAndMagnitudeStayWithinTheActuatorLimits) {
  Scenario scenario;
  scenario.actuator.max_abs_force_n = 0.004;
  scenario.actuator.max_abs_force_rate_nps = 0.01;
  SlaveSystem slave(scenario, make_controller("tuning", scenario));
  ForceCommand command;
  command.force_n = 0.5;  // asks for far more than the actuator may give
  double previous = 0.0;
  for (int k = 0; k < 5000; ++k) {
    slave.step(command, 0.001);
    const double fc = slave.output(command).control_force_n;
    EXPECT_LE(std::abs(fc), 0.004 + 1e-15);
    EXPECT_LE(std::abs(fc - previous), 0.01 * 0.001 * (1 + 1e-9));
    previous = fc;
  }
}

}  // namespace
}  // namespace ffteleop
