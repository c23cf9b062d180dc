#include <gtest/gtest.h>

#include <cmath>

#include "common/core/control/controller_registry.hpp"
#include "common/core/model/command_filter.hpp"
#include "common/core/model/environment.hpp"
#include "common/core/model/operator_model.hpp"
#include "common/core/model/plant.hpp"
#include "common/core/sim/channel.hpp"
#include "common/core/sim/slave_system.hpp"

namespace ffteleop {
namespace {

TEST(Environment, TissueForceIsStiffnessTimesDepthPlusDamping) {
  const Environment env(EnvironmentParams{});
  // K_t(7.5 mm⁻) ≈ 0.25 N/m: 1.875 mN spring + 0.5 mN damping at 1 mm/s (docs/model.md §7 #1).
  EXPECT_NEAR(env.force_n(0.0075 - 1e-12, 0.001), 0.25 * 0.0075 + 0.5 * 0.001, 1e-12);
  EXPECT_NEAR(env.stiffness_n_per_m(0.0), 0.05, 1e-15);
}

TEST(Environment, PunctureDropsTheForceToZero) {
  const Environment env(EnvironmentParams{});
  EXPECT_GT(env.force_n(0.0075 - 1e-9, 0.001), 0.002);
  EXPECT_EQ(env.force_n(0.0075, 0.001), 0.0);
  EXPECT_EQ(env.force_n(0.010, 0.003), 0.0);
}

TEST(Environment, WallForceIsZeroBeforeContactAndContinuousAtContact) {
  const Environment env(EnvironmentParams{});
  EXPECT_EQ(env.force_n(0.015 - 1e-9, 0.003), 0.0);
  EXPECT_EQ(env.force_n(0.015, 0.003), 0.0);
  EXPECT_NEAR(env.force_n(0.015 + 1e-9, 0.003), 150.0 * 1e-9, 1e-15);
  EXPECT_NEAR(env.force_n(0.016, -0.002), 0.150, 1e-12);  // no damping: elastic
}

TEST(Plant, FreeSpaceSteadyVelocityIsForceOverDamping) {
  Scenario scenario;
  scenario.environment.tissue_depth_m = 1e-9;  // air from the start
  scenario.environment.wall_position_m = 10.0;
  scenario.plant.initial_position_m = 0.001;
  SlaveSystem slave(scenario, make_controller("direct", scenario));
  ForceCommand command;
  command.force_n = 0.0002;                                     // Ks = 1: Fc = 0.2 mN
  for (int k = 0; k < 100000; ++k) slave.step(command, 0.001);  // τ = M/Dr = 5 s; 20 τ
  const SlaveOutput out = slave.output(command);
  EXPECT_NEAR(out.velocity_mps, 0.0002 / 0.1, 1e-10);
}

TEST(OperatorModel, StepResponseMatchesTheAnalyticSolution) {
  // Constant e_v = v (ẋ_seen = 0): u(t) = v(kp + ki t) through a lag a, so
  // Fh(t) = v[ki t + (kp − ki/a)(1 − e^{−a t})].
  const OperatorParams p;
  const OperatorModel model(p);
  OperatorState state = model.initial_state();
  const OperatorPerception seen{};
  const double v = p.desired_velocity_mps, a = p.lag_rad_per_s;
  const double kp = p.proportional_gain_n_s_per_m, ki = p.integral_gain_n_per_m;
  const double dt = 0.001;
  for (int k = 1; k <= 3000; ++k) {
    model.step(state, seen, dt);
    const double t = k * dt;
    const double expected = v * (ki * t + (kp - ki / a) * (1.0 - std::exp(-a * t)));
    ASSERT_NEAR(state.force_n, expected, 1e-12 + 1e-9 * std::abs(expected)) << "t=" << t;
  }
  // The exact derivative the master sends: Ḟh = a(u − Fh).
  const OperatorOutput out = model.output(state, seen);
  const double t = 3.0;
  EXPECT_NEAR(out.force_dot_nps, v * (ki + (a * kp - ki) * std::exp(-a * t)), 1e-9);
  EXPECT_NEAR(out.force_ddot_nps2, -v * a * (a * kp - ki) * std::exp(-a * t), 1e-9);
}

TEST(OperatorModel, PushLatchesAtPerceivedContactAndStaysLatched) {
  const OperatorParams p;
  const OperatorModel model(p);
  OperatorState state = model.initial_state();
  model.update_phase(state, {0.0149, 0.001, 0.0});
  EXPECT_EQ(state.phase, OperatorPhase::kMove);
  model.update_phase(state, {0.0150, 0.001, 0.0});
  EXPECT_EQ(state.phase, OperatorPhase::kPush);
  model.update_phase(state, {0.0100, -0.001, 0.0});
  EXPECT_EQ(state.phase, OperatorPhase::kPush);
  // Fh tends to the push force through the lag, without a step.
  const double before = state.force_n;
  model.step(state, {}, 0.001);
  EXPECT_NEAR(state.force_n, before, 0.03 * p.push_force_n);
  for (int k = 0; k < 2000; ++k) model.step(state, {}, 0.001);
  EXPECT_NEAR(state.force_n, p.push_force_n, 1e-12);
}

TEST(CommandFilter, ExactModeScalesTheReceivedDerivatives) {
  CommandFilterParams p;
  p.mode = CommandFilterMode::kExact;
  const CommandFilter filter(p, 3.0);
  ForceCommand c;
  c.force_n = 1.0;
  c.force_dot_nps = 2.0;
  c.force_ddot_nps2 = 4.0;
  const ForceReference r = filter.reference({}, c);
  EXPECT_EQ(r.force_n, 3.0);
  EXPECT_EQ(r.force_dot_nps, 6.0);
  EXPECT_EQ(r.force_ddot_nps2, 12.0);
}

TEST(CommandFilter, FilteredModeIsASecondOrderLowPass) {
  const CommandFilter filter(CommandFilterParams{}, 3.0);
  ForceCommand c;
  c.force_n = 0.001;
  const ForceReference r = filter.reference({0.001, 0.0}, c);
  EXPECT_NEAR(r.force_ddot_nps2, 25.0 * (0.003 - 0.001), 1e-15);
  const CommandFilterState d = filter.derivative({0.0, 0.5}, c);
  EXPECT_EQ(d.force_n, 0.5);
  EXPECT_NEAR(d.force_dot_nps, 25.0 * 0.003 - 2.0 * 4.0 * 5.0 * 0.5, 1e-15);
}

TEST(ConstantDelayChannel, DeliversEachSampleExactlyAfterTheDelay) {
  ConstantDelayChannel<int> channel(100, 1);
  for (int t = 0; t < 300; ++t) {
    channel.send(t, t);
    const auto got = channel.receive(t);
    if (t < 100) {
      EXPECT_FALSE(got.has_value());
    } else {
      ASSERT_TRUE(got.has_value());
      EXPECT_EQ(*got, t - 100);
    }
  }
}

TEST(ConstantDelayChannel, ReturnsTheNewestOfSeveralDueSamples) {
  ConstantDelayChannel<int> channel(10, 5);  // declared period 5, sent every 1: must grow
  for (int t = 0; t < 50; ++t) channel.send(t, t);
  EXPECT_EQ(channel.receive(30), 20);
  EXPECT_FALSE(channel.receive(30).has_value());
  EXPECT_EQ(channel.receive(100), 49);
}

}  // namespace
}  // namespace ffteleop
