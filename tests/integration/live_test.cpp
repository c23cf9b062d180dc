// The live system as separate processes on localhost (issue #3): master and
// slave over Fast DDS, compared with the offline simulator, and killed.
// Every child is killed and reaped by ChildProcess even when a check fails.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "common/edge/rt/realtime.hpp"
#include "lab/analysis/recording_analysis.hpp"
#include "tests/dds/test_domain.hpp"
#include "tests/integration/live_fixture.hpp"
#include "tests/support/child_process.hpp"

namespace ffteleop {
namespace {

using std::chrono::milliseconds;
using testing::ChildProcess;
using testing::wait_until;

class LiveTest : public testing::LiveFixture {
 protected:
  LiveTest() : LiveFixture("ffteleop_live_") {}
  std::vector<std::string> slave_args(const std::string& controller, const std::string& rec) {
    // --rt: SCHED_FIFO keeps a busy CI machine (parallel builds, other tests)
    // from starving the 1 kHz loops into false safe holds; it warns if refused.
    return {FFTELEOP_SLAVE, "--rt",     "--controller",
            controller,     "--domain", std::to_string(domain_.id()),
            "--record",     path(rec)};
  }
  std::vector<std::string> master_args(const std::string& rec, double duration_s) {
    return {FFTELEOP_MASTER, "--rt",    "--domain",   std::to_string(domain_.id()),
            "--record",      path(rec), "--duration", std::to_string(duration_s)};
  }
  dds::testing::TestDomain domain_;
};

TEST_F(LiveTest, KillMinus9OfTheMasterHoldsSafelyAndARestartedMasterResumes) {
  ChildProcess slave(slave_args("tuning", "slave.rec"), path("slave.log"));
  std::optional<ChildProcess> master;
  master.emplace(master_args("master1.rec", 60), path("master1.log"));
  ASSERT_TRUE(wait_until([&] { return latest_status("slave.rec") == SlaveStatus::kActive; },
                         milliseconds(20000)))
      << slave.log() << master->log();
  std::this_thread::sleep_for(milliseconds(2000));  // mid-run: moving through the tissue
  master->signal(SIGKILL);
  const std::int64_t kill_ns = rt::realtime_ns();
  ASSERT_TRUE(master->wait(milliseconds(5000)).has_value());
  ASSERT_TRUE(wait_until([&] { return latest_status("slave.rec") == SlaveStatus::kSafeHold; },
                         milliseconds(5000)));
  std::this_thread::sleep_for(milliseconds(1000));  // the hold ramp (0.5 s) completes
  master.emplace(master_args("master2.rec", 60), path("master2.log"));
  const std::int64_t restart_ns = rt::realtime_ns();
  ASSERT_TRUE(wait_until([&] { return latest_status("slave.rec") == SlaveStatus::kActive; },
                         milliseconds(20000)))
      << slave.log();
  master->signal(SIGTERM);
  slave.signal(SIGTERM);
  EXPECT_EQ(master->wait(milliseconds(5000)), 0);
  EXPECT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();

  const Recording rec = read_recording(path("slave.rec"));
  EXPECT_EQ(rec.stop, ReadStop::kEndOfFile);
  // The last command accepted before the kill, and the first held step after it.
  std::int64_t last_command_ns = 0;
  for (const ReceivedCommandEntry& c : rec.commands_received) {
    if (c.accepted && c.reception_stamp_ns <= kill_ns) last_command_ns = c.reception_stamp_ns;
  }
  ASSERT_GT(last_command_ns, 0);
  const SlaveStepEntry* first_hold = nullptr;
  const SlaveStepEntry* back_active = nullptr;
  const double period_s = scenario_.simulation.step_s;
  const double limit_n = scenario_.actuator.max_abs_force_n;
  const double rate_nps = scenario_.actuator.max_abs_force_rate_nps;
  const SlaveStepEntry* previous = nullptr;
  for (const SlaveStepEntry& s : rec.slave_steps) {
    EXPECT_LE(std::abs(s.out.control_force_n), limit_n);
    EXPECT_LE(std::abs(s.out.control_force_dot_nps), rate_nps * (1 + 1e-9));
    if (s.stamp_ns > last_command_ns && first_hold == nullptr &&
        s.status == SlaveStatus::kSafeHold) {
      first_hold = &s;
    }
    if (first_hold != nullptr && previous != nullptr && back_active == nullptr &&
        previous->status == SlaveStatus::kSafeHold) {
      // While held, the applied command ramps at the configured rate, in time: no step.
      EXPECT_TRUE(testing::hold_factor_follows_ramps(*previous, s, scenario_.safety))
          << previous->hold_factor << " -> " << s.hold_factor;
    }
    if (first_hold != nullptr && back_active == nullptr && s.stamp_ns > restart_ns &&
        s.status == SlaveStatus::kActive) {
      back_active = &s;
    }
    previous = &s;
  }
  ASSERT_NE(first_hold, nullptr);
  const double to_hold_s = static_cast<double>(first_hold->stamp_ns - last_command_ns) * 1e-9;
  std::cout << "SAFE_HOLD " << to_hold_s * 1e3 << " ms after the last command\n";
  EXPECT_LE(to_hold_s, scenario_.safety.command_timeout_s + 2 * period_s);
  EXPECT_NE(back_active, nullptr) << "no ACTIVE after the master restarted";
}

TEST_F(LiveTest, KillMinus9OfTheSlaveIsReportedByTheMasterWithinItsDeadline) {
  std::optional<ChildProcess> slave;
  slave.emplace(slave_args("direct", "slave.rec"), path("slave.log"));
  ChildProcess master(master_args("master.rec", 60), path("master.log"));
  ASSERT_TRUE(wait_until(
      [&] {
        const auto r = try_read("master.rec");
        return r && r->states_received.size() > 1000;
      },
      milliseconds(20000)))
      << master.log();
  slave->signal(SIGKILL);
  const std::int64_t kill_ns = rt::realtime_ns();
  ASSERT_TRUE(slave->wait(milliseconds(5000)).has_value());
  std::this_thread::sleep_for(milliseconds(1000));
  master.signal(SIGTERM);
  EXPECT_EQ(master.wait(milliseconds(5000)), 0) << master.log();

  const Recording m = read_recording(path("master.rec"));
  EXPECT_EQ(m.stop, ReadStop::kEndOfFile);
  std::int64_t last_state_ns = 0;
  for (const ReceivedStateEntry& s : m.states_received) {
    last_state_ns = std::max(last_state_ns, s.reception_stamp_ns);
  }
  const EventEntry* lost = nullptr;
  for (const EventEntry& e : m.events) {
    if (e.kind == EventKind::kPeerLost && e.stamp_ns >= last_state_ns && lost == nullptr) {
      lost = &e;
    }
  }
  ASSERT_NE(lost, nullptr) << master.log();
  const double after_s = static_cast<double>(lost->stamp_ns - last_state_ns) * 1e-9;
  // The master notices on its first tick past the timeout; a tick that ran
  // late notices late by as much. How late its ticks ran between the last
  // state and the report is in its own recording: the send stamps of the
  // commands it sent every tick (docs/testing.md, "Live verdicts").
  const double period_s = scenario_.simulation.step_s;
  double late_s = 0.0;
  std::int64_t previous_send_ns = 0;
  for (const SentCommandEntry& c : m.commands_sent) {
    if (c.send_stamp_ns > last_state_ns && c.send_stamp_ns <= lost->stamp_ns &&
        previous_send_ns != 0) {
      const double gap_s = static_cast<double>(c.send_stamp_ns - previous_send_ns) * 1e-9;
      late_s = std::max(late_s, gap_s - period_s);
    }
    previous_send_ns = c.send_stamp_ns;
  }
  std::cout << "slave loss reported " << after_s * 1e3
            << " ms after its last state; the master's ticks ran up to " << late_s * 1e3
            << " ms late meanwhile\n";
  EXPECT_LE(after_s, scenario_.safety.command_timeout_s + 2 * period_s + late_s);
  EXPECT_NE(master.log().find("slave lost"), std::string::npos);

  // The killed slave's recording is readable up to the kill (flushed every ≤ 100 ms).
  const Recording s = read_recording(path("slave.rec"));
  EXPECT_TRUE(s.stop == ReadStop::kEndOfFile || s.stop == ReadStop::kTruncated)
      << read_stop_name(s.stop) << " " << s.stop_detail;
  ASSERT_FALSE(s.slave_steps.empty());
  EXPECT_GE(s.slave_steps.back().stamp_ns, kill_ns - 150'000'000);
}

// The paper scenario live, no added delay, each controller, against the
// offline simulator with zero delay; round-trip times come from the echoes.
// Its first 30 s: rise, puncture, impact and the contact force happen by then
// (the full 60 s runs in the main job; here it would cost CI 1.5 min more).
// A controller that diverges (learning rate 1e300: non-finite within a
// second) faults the slave: from then on the applied command is zero, every
// state it publishes is finite with status FAULT, and the master accepts
// those states, so the operator sees FAULT rather than a lost slave.
TEST_F(LiveTest, ADivergingControllerFaultsWithZeroForceAndTheMasterSeesFault) {
  std::vector<std::string> args = slave_args("tuning", "slave.rec");
  args.insert(args.end(), {"--set", "backstepping.beta_eps=1e300"});
  ChildProcess slave(args, path("slave.log"));
  ChildProcess master(master_args("master.rec", 60), path("master.log"));
  ASSERT_TRUE(wait_until([&] { return latest_status("slave.rec") == SlaveStatus::kFault; },
                         milliseconds(30000)))
      << slave.log();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto r = try_read("master.rec");
        if (!r) return false;
        std::size_t faults = 0;
        for (const ReceivedStateEntry& e : r->states_received) {
          faults += e.accepted && e.state.status == SlaveStatus::kFault;
        }
        return faults > 500;
      },
      milliseconds(10000)))
      << master.log();
  master.signal(SIGTERM);
  slave.signal(SIGTERM);
  EXPECT_EQ(master.wait(milliseconds(5000)), 0) << master.log();
  EXPECT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();

  const Recording sr = read_recording(path("slave.rec"));
  bool faulted = false;
  std::size_t fault_steps = 0;
  for (const SlaveStepEntry& s : sr.slave_steps) {
    faulted = faulted || s.status == SlaveStatus::kFault;
    if (!faulted) continue;
    ++fault_steps;
    ASSERT_EQ(s.status, SlaveStatus::kFault) << "FAULT is for the rest of the run";
    ASSERT_EQ(s.applied.force_n, 0.0);
    ASSERT_EQ(s.out.control_force_n, 0.0);
    ASSERT_TRUE(std::isfinite(s.out.position_m) && std::isfinite(s.out.velocity_mps));
  }
  EXPECT_GT(fault_steps, 500u);
  for (const SentStateEntry& sent : sr.states_sent) {
    const SlaveState& s = sent.state;
    ASSERT_TRUE(std::isfinite(s.position_m) && std::isfinite(s.velocity_mps) &&
                std::isfinite(s.acceleration_mps2) && std::isfinite(s.measured_force_n) &&
                std::isfinite(s.control_force_n) && std::isfinite(s.desired_force_n))
        << "state seq " << s.seq << " is not finite";
  }
  const Recording mr = read_recording(path("master.rec"));
  std::size_t refused = 0;
  for (const ReceivedStateEntry& e : mr.states_received) refused += !e.accepted;
  EXPECT_EQ(refused, 0u) << "the master refused slave states";
  EXPECT_NE(master.log().find("FAULT"), std::string::npos) << master.log();
  EXPECT_TRUE(processes_left_behind().empty());
}

TEST_F(LiveTest, PaperScenarioWithoutAddedDelayMatchesTheOfflineSimulator) {
  constexpr double kDuration_s = 30.0;
  const std::vector<std::string> no_delay = {
      "--set", "link.forward_delay_s=0",
      "--set", "link.backward_delay_s=0",
      "--set", "simulation.duration_s=" + std::to_string(kDuration_s)};
  Scenario offline_scenario = scenario_;
  offline_scenario.link.forward_delay_s = 0;
  offline_scenario.link.backward_delay_s = 0;
  offline_scenario.simulation.duration_s = kDuration_s;
  for (const std::string controller : {"direct", "backstepping", "tuning"}) {
    SCOPED_TRACE(controller);
    std::vector<std::string> s_args = slave_args(controller, controller + "-slave.rec");
    std::vector<std::string> m_args = master_args(controller + "-master.rec", kDuration_s + 0.5);
    s_args.insert(s_args.end(), no_delay.begin(), no_delay.end());
    m_args.insert(m_args.end(), no_delay.begin(), no_delay.end());
    ChildProcess slave(s_args, path(controller + "-slave.log"));
    ChildProcess master(m_args, path(controller + "-master.log"));
    ASSERT_EQ(master.wait(milliseconds(100000)), 0) << master.log();
    slave.signal(SIGTERM);
    ASSERT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();

    std::vector<Recording> recs = {read_recording(path(controller + "-master.rec")),
                                   read_recording(path(controller + "-slave.rec"))};
    const RunAnalysis a = analyze_run({&recs[0], &recs[1]});
    ASSERT_TRUE(a.metrics.has_value());
    const Metrics& live = *a.metrics;
    const Metrics offline = Simulator(offline_scenario, controller).run().metrics;
    // Tolerances: live adds ~0.1 ms of transport and up to a period of loop
    // phase to the 0-delay loop, and VM hiccups can cost a safe hold.
    auto near = [](const char* what, const std::optional<double>& l, const std::optional<double>& o,
                   double rel) {
      ASSERT_TRUE(l && o) << what;
      EXPECT_NEAR(*l, *o, rel * std::abs(*o)) << what << " live " << *l << " offline " << *o;
    };
    near("rise_time_s", live.rise_time_s, offline.rise_time_s, 0.10);
    near("puncture_overshoot_mps", live.puncture_overshoot_mps, offline.puncture_overshoot_mps,
         0.05);
    near("impact_force_n", live.impact_force_n, offline.impact_force_n, 0.05);
    near("peak_contact_force_n", live.peak_contact_force_n, offline.peak_contact_force_n, 0.05);
    // Total variation also sums the live command's timing noise: a period that
    // receives no command and the next that receives two make Fc step twice.
    near("control_tv_n", live.control_tv_n, offline.control_tv_n, 0.25);
    near("max_abs_fc_dot_nps", live.max_abs_fc_dot_nps, offline.max_abs_fc_dot_nps, 0.10);
    ASSERT_TRUE(a.round_trip.has_value());
    EXPECT_GT(a.round_trip->count, 25000u);
    EXPECT_LT(a.round_trip->p50_ms, 5.0);
    std::cout << controller << ": RTT p50 " << a.round_trip->p50_ms << " ms, p99 "
              << a.round_trip->p99_ms << " ms\n";
  }
}

}  // namespace
}  // namespace ffteleop
