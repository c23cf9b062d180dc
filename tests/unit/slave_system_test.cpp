// SlaveSystem with controllers defined here (none is registered in the
// product): a discrete-time one, updated once per step and held over it, and
// the declared feed-through.
#include "common/core/sim/slave_system.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace ffteleop {
namespace {

// A discrete integral force controller: u[k+1] = u[k] + ki·dt·(Fd − Fm),
// Fc = u. Discrete state [u, number of updates, t of the last update]; it
// records every (t, dt, Fd) it was updated with.
class DiscreteIntegral final : public Controller {
 public:
  struct Call {
    double t_s, dt_s, fd_n;
  };
  explicit DiscreteIntegral(std::vector<Call>* calls) : calls_(calls) {}

  double force_scale() const override { return 1.0; }
  bool uses_command_filter() const override { return false; }
  bool has_direct_feedthrough() const override { return false; }
  int state_size() const override { return 0; }
  int discrete_state_size() const override { return 3; }
  void initial_state(StateRef state) const override { state.setZero(); }
  double control_force_n(const ConstStateRef& state, const ControlInput&,
                         ControllerWorkspace*) const override {
    return state[0];
  }
  double derivative(const ConstStateRef&, const ControlInput&, StateRef,
                    ControllerWorkspace*) const override {
    return 0.0;
  }
  void update(double t_s, double dt_s, const ConstStateRef& state, const ControlInput& in,
              StateRef next, ControllerWorkspace*) const override {
    calls_->push_back({t_s, dt_s, in.desired.force_n});
    next[0] = state[0] + kKi * dt_s * (in.desired.force_n - in.measured_force_n);
    next[1] = state[1] + 1.0;
    next[2] = t_s;
  }
  std::span<const DiagnosticSpec> diagnostic_specs() const override { return kSpecs; }
  void diagnostics(const ConstStateRef& state, const ControlInput& in, std::span<double> out,
                   ControllerWorkspace*) const override {
    out[0] = in.desired.force_n - in.measured_force_n;
    out[1] = state[1];
  }

  static constexpr double kKi = 5.0;  // 1/s

 private:
  static constexpr DiagnosticSpec kSpecs[] = {{"error_n", "N"}, {"updates", ""}};
  std::vector<Call>* calls_;
};

Scenario fast_actuator() {
  Scenario s;
  s.actuator.max_abs_force_rate_nps = 1e6;  // the rate limit out of the way
  return s;
}

TEST(SlaveSystemDiscrete, UpdatesOncePerStepFromTheStepsStartAndHoldsTheForce) {
  std::vector<DiscreteIntegral::Call> calls;
  const Scenario scenario = fast_actuator();
  SlaveSystem slave(scenario, std::make_unique<DiscreteIntegral>(&calls));
  const int base = SlaveSystem::kControllerOffset;
  ASSERT_EQ(slave.state().size(), base + 3);

  ForceCommand command;
  command.force_n = 0.004;
  const double dt = 0.001;
  double u = 0.0;  // the expected discrete state
  for (int k = 0; k < 50; ++k) {
    const SlaveOutput out = slave.output(command);
    // Fc over the next step is the discrete state now (no feed-through).
    EXPECT_DOUBLE_EQ(out.control_force_n, u) << k;
    const std::span<const double> d = slave.diagnostics(command);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_EQ(d[1], k);
    const double fm = out.measured_force_n;
    slave.step(command, dt);
    u += DiscreteIntegral::kKi * dt * (command.force_n - fm);
    ASSERT_EQ(calls.size(), static_cast<std::size_t>(k + 1));
    EXPECT_NEAR(calls.back().t_s, k * dt, 1e-12);
    EXPECT_EQ(calls.back().dt_s, dt);
    EXPECT_EQ(calls.back().fd_n, command.force_n);
    EXPECT_DOUBLE_EQ(slave.state()[base + 0], u);
    EXPECT_EQ(slave.state()[base + 1], k + 1);  // not integrated: exactly one per step
  }
  EXPECT_GT(u, 0.0);
  EXPECT_GT(slave.state()[SlaveSystem::kVelocity], 0.0);  // the held force moved the robot
}

TEST(SlaveSystemDiscrete, TheHeldForceMovesTheRobotAsAConstantForceWould) {
  // Over one step a discrete controller's force is constant: the same step as
  // a stateless controller that returns that constant.
  std::vector<DiscreteIntegral::Call> calls;
  const Scenario scenario = fast_actuator();
  SlaveSystem discrete(scenario, std::make_unique<DiscreteIntegral>(&calls));
  discrete.mutable_state()[SlaveSystem::kControllerOffset] = 0.003;  // u = 3 mN

  class Constant final : public Controller {
   public:
    double force_scale() const override { return 1.0; }
    bool uses_command_filter() const override { return false; }
    bool has_direct_feedthrough() const override { return true; }
    int state_size() const override { return 0; }
    void initial_state(StateRef) const override {}
    double control_force_n(const ConstStateRef&, const ControlInput&,
                           ControllerWorkspace*) const override {
      return 0.003;
    }
    double derivative(const ConstStateRef&, const ControlInput&, StateRef,
                      ControllerWorkspace*) const override {
      return 0.0;
    }
  };
  SlaveSystem constant(scenario, std::make_unique<Constant>());
  ForceCommand command;
  discrete.step(command, 0.001);
  constant.step(command, 0.001);
  EXPECT_EQ(discrete.state()[SlaveSystem::kPosition], constant.state()[SlaveSystem::kPosition]);
  EXPECT_EQ(discrete.state()[SlaveSystem::kVelocity], constant.state()[SlaveSystem::kVelocity]);
  EXPECT_GT(constant.state()[SlaveSystem::kVelocity], 0.0);
}

TEST(SlaveSystemDiscrete, ResetRestoresTheDiscreteStateAndTime) {
  std::vector<DiscreteIntegral::Call> calls;
  SlaveSystem slave(fast_actuator(), std::make_unique<DiscreteIntegral>(&calls));
  ForceCommand command;
  command.force_n = 0.004;
  for (int k = 0; k < 5; ++k) slave.step(command, 0.001);
  EXPECT_NEAR(slave.time_s(), 0.005, 1e-15);
  slave.reset();
  EXPECT_EQ(slave.time_s(), 0.0);
  EXPECT_EQ(slave.state()[SlaveSystem::kControllerOffset + 1], 0.0);
  slave.step(command, 0.001);
  EXPECT_EQ(calls.back().t_s, 0.0);
}

}  // namespace
}  // namespace ffteleop
