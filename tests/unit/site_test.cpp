// The two ends as shared classes (common/core/site/): the safety path at the
// slave end, FAULT handling, and the link-layer and master-controller hooks,
// offline through the Simulator and on a SlaveSite fed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/link/link_layers.hpp"
#include "common/core/master/master_controller.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/core/site/slave_site.hpp"
#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {
namespace {

enum class Where { kMasterSend, kMasterReceive, kSlaveReceive, kSlaveSend, kOnState, kOnCommand };

struct Call {
  Where where;
  double t_s;
  std::uint64_t seq;
  double value;  // force_n of a command, position_m of a state
};

using Log = std::vector<Call>;

constexpr double kCommandOffsetN = 0.001;  // the test layer's mark on every command
constexpr double kStateOffsetM = 1e-6;     // ... and on every state

// A link layer that marks what it passes and logs every call.
class TestMasterPort final : public MasterPort {
 public:
  explicit TestMasterPort(Log& log) : log_(log) {}
  void before_send(ForceCommand& c, const PortTime& t) override {
    c.force_n += kCommandOffsetN;
    log_.push_back({Where::kMasterSend, t.t_s, c.seq, c.force_n});
  }
  void after_receive(SlaveState& s, const PortTime& t) override {
    log_.push_back({Where::kMasterReceive, t.t_s, s.seq, s.position_m});
  }
  void display(OperatorPerception&, double, const PortTime&) override {}

 private:
  Log& log_;
};

class TestSlavePort final : public SlavePort {
 public:
  explicit TestSlavePort(Log& log) : log_(log) {}
  void after_receive(ForceCommand& c, const PortTime& t) override {
    log_.push_back({Where::kSlaveReceive, t.t_s, c.seq, c.force_n});
  }
  void channel_output(ForceCommand&, const SlaveFlow&, const PortTime&) override {}
  void deliver(ForceCommand&, const SlaveFlow&, const PortTime&) override {}
  void before_send(SlaveState& s, const PortTime& t) override {
    s.position_m += kStateOffsetM;
    log_.push_back({Where::kSlaveSend, t.t_s, s.seq, s.position_m});
  }

 private:
  Log& log_;
};

class TestMasterController final : public MasterController {
 public:
  explicit TestMasterController(Log& log) : log_(log) {}
  void on_state(SlaveState& s, const PortTime& t) override {
    log_.push_back({Where::kOnState, t.t_s, s.seq, s.position_m});
  }
  void on_command(ForceCommand& c, const PortTime& t) override {
    log_.push_back({Where::kOnCommand, t.t_s, c.seq, c.force_n});
  }

 private:
  Log& log_;
};

class RowCollector final : public TraceObserver {
 public:
  void on_row(const TraceRow& row) override { rows.push_back(row.applied_command.force_n); }
  std::vector<double> rows;
};

std::vector<Call> calls_at(const Log& log, Where where) {
  std::vector<Call> out;
  for (const Call& c : log) {
    if (c.where == where) out.push_back(c);
  }
  return out;
}

Scenario short_scenario(double duration_s) {
  Scenario s;  // the paper's, 100 ms each way
  s.simulation.duration_s = duration_s;
  return s;
}

TEST(SiteTest, LinkLayerAndMasterControllerRunOfflineAtTheRightPointsOnTheRightSamples) {
  const Scenario scenario = short_scenario(1.0);
  Log log;
  log.reserve(10000);
  TestMasterPort master_port(log);
  TestSlavePort slave_port(log);
  TestMasterController controller(log);
  SimulatorOptions options;
  options.master_port = &master_port;
  options.slave_port = &slave_port;
  options.master_controller = &controller;
  Simulator sim(scenario, "direct", options);
  RowCollector rows;
  const SimulationResult r = sim.run(&rows);
  ASSERT_EQ(r.steps, 1000);

  // Master: every tick the controller, then the port, sees the command.
  const auto sent = calls_at(log, Where::kMasterSend);
  const auto commanded = calls_at(log, Where::kOnCommand);
  ASSERT_EQ(sent.size(), 1001u);
  ASSERT_EQ(commanded.size(), 1001u);
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(sent[k].seq, k + 1);
    EXPECT_NEAR(sent[k].t_s, 1e-3 * static_cast<double>(k), 1e-12);
    EXPECT_DOUBLE_EQ(sent[k].value, commanded[k].value + kCommandOffsetN);
  }
  // Slave: each command after the 100 ms link, as the master's port sent it.
  const auto received = calls_at(log, Where::kSlaveReceive);
  ASSERT_EQ(received.size(), 901u);  // sent at 0 … 0.9 s
  for (std::size_t i = 0; i < received.size(); ++i) {
    EXPECT_EQ(received[i].seq, sent[i].seq);
    EXPECT_NEAR(received[i].t_s, sent[i].t_s + 0.1, 1e-9);
    EXPECT_EQ(received[i].value, sent[i].value);
  }
  // Master receives each state 100 ms after the slave's port marked it, and
  // the master controller sees it right after the port, before the operator.
  const auto states_sent = calls_at(log, Where::kSlaveSend);
  const auto states_received = calls_at(log, Where::kMasterReceive);
  const auto on_state = calls_at(log, Where::kOnState);
  ASSERT_EQ(states_sent.size(), 1001u);
  ASSERT_EQ(states_received.size(), 901u);
  ASSERT_EQ(on_state.size(), 901u);
  for (std::size_t i = 0; i < states_received.size(); ++i) {
    EXPECT_EQ(states_received[i].seq, states_sent[i].seq);
    EXPECT_NEAR(states_received[i].t_s, states_sent[i].t_s + 0.1, 1e-9);
    EXPECT_EQ(states_received[i].value, states_sent[i].value);
    EXPECT_EQ(on_state[i].seq, states_received[i].seq);
  }
  for (std::size_t i = 1; i < log.size(); ++i) {
    if (log[i].where == Where::kOnState) {
      EXPECT_EQ(log[i - 1].where, Where::kMasterReceive);
    }
    if (log[i].where == Where::kMasterSend) {
      EXPECT_EQ(log[i - 1].where, Where::kOnCommand);
    }
  }
  // What the slave applies is the port's output (times the hold factor, 1
  // once the activation ramp is over: 0.119 s + 0.2 s).
  ASSERT_EQ(rows.rows.size(), 1001u);
  for (std::size_t i = 400; i <= 1000; ++i) {
    EXPECT_EQ(rows.rows[i], received[i - 100].value) << "tick " << i;
  }
}

TEST(SiteTest, IdealizedBypassesTheSafeHoldAndTheDefaultRunsIt) {
  const Scenario scenario = short_scenario(2.0);
  SimulatorOptions idealized;
  idealized.idealized = true;
  const SimulationResult ideal = Simulator(scenario, "tuning", idealized).run();
  const SimulationResult safe = Simulator(scenario, "tuning").run();
  EXPECT_TRUE(ideal.safety.idealized);
  EXPECT_EQ(ideal.safety.safe_hold_s, 0.0);
  EXPECT_EQ(ideal.safety.commands[0], 1901u);
  // The slave starts held: the first command arrives at 0.1 s, the 20-command
  // resume run ends at 0.119 s (docs/reliability.md, "Safe hold").
  EXPECT_FALSE(safe.safety.idealized);
  EXPECT_NEAR(safe.safety.safe_hold_s, 0.119, 1e-9);
  EXPECT_EQ(safe.safety.safe_hold_entries, 0u);  // it never went back to SAFE_HOLD
  EXPECT_EQ(safe.safety.commands[0], 1901u);
  for (int r = 1; r < kRejectReasonCount; ++r) EXPECT_EQ(safe.safety.commands[r], 0u);
  EXPECT_EQ(safe.safety.deadline_misses, 0u);
}

// A stand-in for the live loop's sink: verdicts and events in order.
class EventLog final : public SlaveSiteEvents {
 public:
  void command_verdict(std::size_t, RejectReason reason) override { verdicts.push_back(reason); }
  void status_changed(std::int64_t, const SupervisorOutput& safety) override {
    statuses.push_back(safety.status);
  }
  void fault(std::int64_t, const char* why) override { faults.push_back(why); }
  std::vector<RejectReason> verdicts;
  std::vector<SlaveStatus> statuses;
  std::vector<std::string> faults;
};

ForceCommand command(std::uint64_t seq, double force_n) {
  ForceCommand c;
  c.seq = seq;
  c.stream_id = 7;
  c.force_n = force_n;
  return c;
}

TEST(SiteTest, RefusedCommandsNeverReachThePortAndSilenceHolds) {
  const Scenario scenario = short_scenario(1.0);
  Log log;
  auto port = std::make_unique<TestSlavePort>(log);
  SlaveSite site(scenario, make_controller("direct", scenario), std::move(port), {false, 3});
  EventLog events;
  std::int64_t now_ns = 5'000'000'000;  // any monotonic origin
  for (std::uint64_t seq = 1; seq <= 30; ++seq, now_ns += 1'000'000) {
    // Each tick a fresh command and a replay of the first one.
    const InboundSample<ForceCommand> in[2] = {{command(seq, 0.0001), true, 0},
                                               {command(1, 0.5), true, 0}};
    const SlaveTick& t = site.tick({now_ns, now_ns, in, {}}, events);
    EXPECT_EQ(t.newest.seq, seq);
    EXPECT_EQ(t.state.stream_id, 3u);
    EXPECT_EQ(t.state.command_seq, seq);
    site.advance(0, events);
  }
  ASSERT_EQ(events.verdicts.size(), 60u);
  EXPECT_EQ(events.verdicts[0], RejectReason::kNone);
  EXPECT_EQ(events.verdicts[1], RejectReason::kOldOrDuplicateSeq);  // seq 1 twice in a tick
  EXPECT_EQ(site.validator().rejected(RejectReason::kOldOrDuplicateSeq), 30u);
  // Only the accepted ones passed the port, each once, in order.
  const auto received = calls_at(log, Where::kSlaveReceive);
  ASSERT_EQ(received.size(), 30u);
  for (std::size_t i = 0; i < received.size(); ++i) EXPECT_EQ(received[i].seq, i + 1);
  ASSERT_EQ(events.statuses.size(), 1u);
  EXPECT_EQ(events.statuses[0], SlaveStatus::kActive);  // after 20 in a row
  EXPECT_EQ(site.last().hold_factor, 1.0);              // 0.1 mN: no activation ramp

  // Silence: SAFE_HOLD after the 20 ms watchdog, the factor ramping down.
  double factor = 1.0;
  for (int k = 0; k < 100; ++k, now_ns += 1'000'000) {
    const SlaveTick& t = site.tick({now_ns, now_ns, {}, {}}, events);
    EXPECT_LE(t.hold_factor, factor);
    factor = t.hold_factor;
    site.advance(0, events);
  }
  ASSERT_EQ(events.statuses.size(), 2u);
  EXPECT_EQ(events.statuses[1], SlaveStatus::kSafeHold);
  EXPECT_EQ(site.last().state.status, SlaveStatus::kSafeHold);
  // Held from the tick 21 ms after the last command on: 80 ticks of ramp.
  EXPECT_NEAR(factor, 1.0 - 0.080 / scenario.safety.hold_ramp_s, 1e-9);
}

TEST(SiteTest, NonFiniteOutputFaultsWithTheLastFiniteStateAndZeroCommand) {
  // Idealized: the validator would refuse the NaN, so nothing else lets it in.
  const Scenario scenario = short_scenario(1.0);
  SlaveSite site(scenario, make_controller("direct", scenario),
                 std::make_unique<PassthroughSlavePort>(), {true, 3});
  EventLog events;
  std::int64_t now_ns = 0;
  for (std::uint64_t seq = 1; seq <= 5; ++seq, now_ns += 1'000'000) {
    const InboundSample<ForceCommand> in[1] = {{command(seq, 0.01), true, 0}};
    site.tick({now_ns, now_ns, in, {}}, events);
    site.advance(0, events);
  }
  const SlaveOutput good = site.last().output;
  const InboundSample<ForceCommand> nan[1] = {
      {command(6, std::numeric_limits<double>::quiet_NaN()), true, 0}};
  const SlaveTick& t = site.tick({now_ns, now_ns, nan, {}}, events);
  EXPECT_TRUE(t.fault);
  ASSERT_EQ(events.faults.size(), 1u);
  EXPECT_EQ(events.faults[0], "non-finite controller output: controller diverged");
  EXPECT_EQ(t.state.status, SlaveStatus::kFault);
  EXPECT_EQ(t.hold_factor, 0.0);
  EXPECT_TRUE(is_finite(t.output));
  EXPECT_EQ(t.output.position_m, good.position_m);
  EXPECT_EQ(t.output.control_force_n, 0.0);
  EXPECT_FALSE(is_finite(t.raw_output));
  EXPECT_TRUE(t.diagnostics.empty());
  const Eigen::VectorXd before = site.system().state();
  site.advance(3, events);  // never stepped again
  EXPECT_TRUE(site.system().state().isApprox(before));
  EXPECT_EQ(events.faults.size(), 1u);
}

TEST(SiteTest, ScenarioNamesRegisteredLinkLayersAndMasterControllers) {
  Scenario s;
  EXPECT_EQ(s.passivity.method, "none");
  EXPECT_EQ(s.master.controller, "none");
  EXPECT_NO_THROW(validate(s, "test"));
  s.passivity.method = "smith";
  try {
    validate(s, "test");
    FAIL() << "unregistered passivity method accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("passivity.method"), std::string::npos) << what;
    EXPECT_NE(what.find("registered: none, tdpa, wave"), std::string::npos) << what;
  }
  EXPECT_THROW(make_master_port(s), std::invalid_argument);
  EXPECT_THROW(make_slave_port(s), std::invalid_argument);
  s.passivity.method = "none";
  s.master.controller = "wave";
  try {
    validate(s, "test");
    FAIL() << "unregistered master controller accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("master.controller"), std::string::npos) << what;
    EXPECT_NE(what.find("registered: none"), std::string::npos) << what;
  }
  EXPECT_THROW(make_master_controller(s), std::invalid_argument);
}

}  // namespace
}  // namespace ffteleop
