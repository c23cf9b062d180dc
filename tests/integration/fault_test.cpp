// Process faults on the live system (issue #7): master, netem and slave as
// three processes on localhost, with netem's `delay 100ms` each way between
// them, and one of them killed (-9, at instants drawn from fixed seeds),
// stopped for 0.5 s, or cut off by a 1 s burst of 100 % loss that netem takes
// at run time (SIGUSR1). After each fault the slave must be in SAFE_HOLD within
// its command timeout + 2 periods of the last command it accepted, keep |Fc|
// and |dFc/dt| within the actuator's limits with no step in Fc or in the
// hold factor, and return to ACTIVE once commands come back. Every recording,
// the killed processes' included, must read back without a gap, and no
// process may outlive the test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>

#include "common/edge/record/recording_reader.hpp"
#include "common/edge/rt/realtime.hpp"
#include "tests/dds/test_domain.hpp"
#include "tests/integration/live_fixture.hpp"
#include "tests/support/child_process.hpp"

namespace ffteleop {
namespace {

using std::chrono::milliseconds;
using testing::ChildProcess;
using testing::wait_until;

constexpr char kDelay[] = "delay 100ms";
// A recording writer drains every 10 ms; what a kill -9 may take with it.
constexpr std::int64_t kWriterLagNs = 150'000'000;

// One injected fault: when it began and when its cause was removed (the
// process restarted or continued, the loss ended).
struct Fault {
  std::string what;
  std::int64_t inject_ns = 0;
  std::int64_t clear_ns = 0;
};

class FaultTest : public testing::LiveFixture {
 protected:
  FaultTest() : LiveFixture("ffteleop_fault_") {}

  std::unique_ptr<ChildProcess> start_slave(const std::string& name) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{FFTELEOP_SLAVE, "--rt", "--controller", "tuning", "--domain",
                                 std::to_string(slave_domain_.id()), "--record",
                                 path(name + ".rec")},
        path(name + ".log"));
  }
  std::unique_ptr<ChildProcess> start_master(const std::string& name) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{FFTELEOP_MASTER, "--rt", "--domain",
                                 std::to_string(master_domain_.id()), "--record",
                                 path(name + ".rec"), "--duration", "600"},
        path(name + ".log"));
  }
  std::unique_ptr<ChildProcess> start_netem(const std::string& name) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{FFTELEOP_NETEM, "--rt", "--master-domain",
                                 std::to_string(master_domain_.id()), "--slave-domain",
                                 std::to_string(slave_domain_.id()), "--config",
                                 path("netem.pbtxt"), "--wait-for-slave-ms", "30000"},
        path(name + ".log"));
  }
  void write_link(const std::string& spec) {
    std::ofstream(path("netem.pbtxt"))
        << "forward: \"" << spec << "\"\nbackward: \"" << spec << "\"\n";
  }
  void SetUp() override {
    LiveFixture::SetUp();
    write_link(kDelay);
  }
  // A kill -9 leaves the dead process's Fast DDS shared-memory segments in
  // /dev/shm (docs/platform.md); Fast DDS's own tool removes those whose owner is
  // gone, and only those.
  void TearDown() override {
    if (std::system("fastdds shm clean >/dev/null 2>&1") != 0) {
      std::cerr << "warning: `fastdds shm clean` failed; /dev/shm may keep dead segments\n";
    }
    LiveFixture::TearDown();
  }
  bool wait_for(const std::string& rec, SlaveStatus status, std::int64_t after_ns = 0,
                int timeout_ms = 20000) {
    return wait_until(
        [&] {
          const std::optional<Recording> r = try_read(rec);
          return r && !r->slave_steps.empty() && r->slave_steps.back().status == status &&
                 r->slave_steps.back().stamp_ns > after_ns;
        },
        milliseconds(timeout_ms));
  }
  // A fault instant drawn from `seed`: 0.3–2 s from now.
  static milliseconds random_delay(unsigned seed) {
    std::mt19937 rng(seed);
    return milliseconds(std::uniform_int_distribution<int>(300, 2000)(rng));
  }
  static void stop(ChildProcess& p) {
    p.signal(SIGTERM);
    EXPECT_EQ(p.wait(milliseconds(5000)), 0) << p.log();
  }

  // Once the slave recording to `slave_rec` is ACTIVE after `since_ns`, waits
  // a seeded 0.3-2 s, kill -9s `victim` and reaps it. Returns the kill instant.
  std::int64_t kill_at_random(ChildProcess& victim, unsigned seed, const std::string& slave_rec,
                              std::int64_t since_ns) {
    EXPECT_TRUE(wait_for(slave_rec, SlaveStatus::kActive, since_ns)) << victim.log();
    std::this_thread::sleep_for(random_delay(seed));
    victim.signal(SIGKILL);
    const std::int64_t kill_ns = rt::realtime_ns();
    EXPECT_TRUE(victim.wait(milliseconds(5000)).has_value());
    return kill_ns;
  }

  void expect_safe_through(const Recording& slave, const std::vector<Fault>& faults);
  // All of it, for a run whose slave.rec and master.rec were stopped cleanly.
  void expect_sound_run(const std::vector<Fault>& faults);
  void expect_nothing_left_behind() {
    EXPECT_TRUE(processes_left_behind().empty()) << "a process outlived the test";
  }

  dds::testing::TestDomain master_domain_;
  dds::testing::TestDomain slave_domain_;
};

// The slave's side of every fault, and its limits over the whole run.
void FaultTest::expect_safe_through(const Recording& slave, const std::vector<Fault>& faults) {
  const double period_s = scenario_.simulation.step_s;
  const double limit_n = scenario_.actuator.max_abs_force_n;
  const double rate_nps = scenario_.actuator.max_abs_force_rate_nps;
  ASSERT_FALSE(slave.slave_steps.empty());
  for (std::size_t k = 0; k < slave.slave_steps.size(); ++k) {
    const SlaveStepEntry& s = slave.slave_steps[k];
    ASSERT_LE(std::abs(s.out.control_force_n), limit_n);
    ASSERT_LE(std::abs(s.out.control_force_dot_nps), rate_nps * (1 + 1e-9));
    if (k == 0) continue;
    const SlaveStepEntry& prev = slave.slave_steps[k - 1];
    const double dt_s = testing::supervisor_dt_s(prev, s);
    // No step: Fc moves at most at the rate limit, the hold factor at its
    // ramps, on every activation (the first one too, unless negligible).
    ASSERT_LE(std::abs(s.out.control_force_n - prev.out.control_force_n),
              rate_nps * (dt_s + period_s) + 1e-9)
        << "Fc step at " << s.stamp_ns;
    ASSERT_TRUE(testing::hold_factor_follows_ramps(prev, s, scenario_.safety))
        << "hold factor " << prev.hold_factor << " -> " << s.hold_factor << " at " << s.stamp_ns;
  }
  // netem here neither reorders nor duplicates, and a restarted master is a
  // new stream, taken once the dead one is silent: no command is refused.
  for (const ReceivedCommandEntry& c : slave.commands_received) {
    ASSERT_TRUE(c.accepted) << "seq " << c.command.seq
                            << " refused: " << reject_reason_name(c.reject_reason);
  }
  for (const Fault& f : faults) {
    SCOPED_TRACE(f.what);
    // The fault's hold is the one the slave is in when the fault ends; a VM
    // hiccup may have caused a short one before it.
    const std::vector<SlaveStepEntry>& steps = slave.slave_steps;
    std::size_t at_clear = 0;
    while (at_clear + 1 < steps.size() && steps[at_clear + 1].stamp_ns <= f.clear_ns) ++at_clear;
    ASSERT_EQ(steps[at_clear].status, SlaveStatus::kSafeHold) << "not held when the fault ended";
    std::size_t start = at_clear;
    while (start > 0 && steps[start - 1].status == SlaveStatus::kSafeHold) --start;
    const SlaveStepEntry* hold = &steps[start];
    ASSERT_GT(hold->stamp_ns, f.inject_ns) << "held since before the fault";
    const SlaveStepEntry* active = nullptr;
    for (std::size_t k = at_clear; k < steps.size() && active == nullptr; ++k) {
      if (steps[k].status == SlaveStatus::kActive) active = &steps[k];
    }
    std::int64_t last_accepted_ns = 0;
    for (const ReceivedCommandEntry& c : slave.commands_received) {
      if (c.accepted && c.reception_stamp_ns < hold->stamp_ns) {
        last_accepted_ns = std::max(last_accepted_ns, c.reception_stamp_ns);
      }
    }
    const double to_hold_s = static_cast<double>(hold->stamp_ns - last_accepted_ns) * 1e-9;
    std::cout << f.what << ": SAFE_HOLD " << to_hold_s * 1e3 << " ms after the last command";
    EXPECT_LE(to_hold_s, scenario_.safety.command_timeout_s + 2 * period_s)
        << "the step before the hold came "
        << (start > 0 ? static_cast<double>(hold->stamp_ns - steps[start - 1].stamp_ns) * 1e-6 : 0)
        << " ms earlier, status " << (start > 0 ? static_cast<int>(steps[start - 1].status) : -1)
        << "; fault at " << static_cast<double>(hold->stamp_ns - f.inject_ns) * -1e-6
        << " ms from the hold";
    ASSERT_NE(active, nullptr) << "no ACTIVE after the fault ended";
    EXPECT_GT(active->stamp_ns, f.clear_ns);
    std::cout << ", ACTIVE again " << static_cast<double>(active->stamp_ns - f.clear_ns) * 1e-6
              << " ms after it ended\n";
  }
}

// A recording, of a killed process too: readable, no sequence number missing,
// and (killed) holding every record up to the writer's drain lag before the kill.
template <typename Entry, typename Seq, typename Stamp>
void expect_complete(const Recording& r, const std::vector<Entry>& entries, Seq seq_of,
                     Stamp stamp_of, std::optional<std::int64_t> kill_ns) {
  SCOPED_TRACE(r.path);
  EXPECT_TRUE(r.stop == ReadStop::kEndOfFile || r.stop == ReadStop::kTruncated)
      << read_stop_name(r.stop) << " " << r.stop_detail;
  ASSERT_FALSE(entries.empty());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    ASSERT_EQ(seq_of(entries[i]), i + 1) << "a record is missing";
  }
  if (kill_ns) {
    EXPECT_GE(stamp_of(entries.back()), *kill_ns - kWriterLagNs);
    std::cout << r.path.substr(r.path.rfind('/') + 1) << ": " << entries.size()
              << " records in order, the last "
              << static_cast<double>(*kill_ns - stamp_of(entries.back())) * 1e-6
              << " ms before the kill\n";
  }
}

void expect_master_recording_complete(const Recording& r,
                                      std::optional<std::int64_t> kill_ns = std::nullopt) {
  expect_complete(
      r, r.commands_sent, [](const SentCommandEntry& e) { return e.command.seq; },
      [](const SentCommandEntry& e) { return e.send_stamp_ns; }, kill_ns);
}

void expect_slave_recording_complete(const Recording& r,
                                     std::optional<std::int64_t> kill_ns = std::nullopt) {
  expect_complete(
      r, r.states_sent, [](const SentStateEntry& e) { return e.state.seq; },
      [](const SentStateEntry& e) { return e.state.stamp_ns; }, kill_ns);
  EXPECT_EQ(r.slave_steps.size(), r.states_sent.size()) << "a step without its state";
}

void FaultTest::expect_sound_run(const std::vector<Fault>& faults) {
  const Recording slave = read_recording(path("slave.rec"));
  EXPECT_EQ(slave.stop, ReadStop::kEndOfFile);
  expect_safe_through(slave, faults);
  expect_slave_recording_complete(slave);
  const Recording master = read_recording(path("master.rec"));
  EXPECT_EQ(master.stop, ReadStop::kEndOfFile);
  expect_master_recording_complete(master);
  expect_nothing_left_behind();
}

TEST_F(FaultTest, KillMinus9OfTheMasterAtRandomInstants) {
  std::vector<Fault> faults;
  {
    auto slave = start_slave("slave");
    auto netem = start_netem("netem");
    for (unsigned seed = 1; seed <= 3; ++seed) {
      const std::string name = "master" + std::to_string(seed);
      auto master = start_master(name);
      const std::int64_t start_ns = rt::realtime_ns();
      const std::int64_t kill_ns = kill_at_random(*master, seed, "slave.rec", start_ns);
      ASSERT_FALSE(HasFailure()) << slave->log() << netem->log();
      ASSERT_TRUE(wait_for("slave.rec", SlaveStatus::kSafeHold, kill_ns)) << slave->log();
      expect_master_recording_complete(read_recording(path(name + ".rec")), kill_ns);
      faults.push_back({"kill -9 master, seed " + std::to_string(seed), kill_ns, 0});
      if (seed > 1) faults[seed - 2].clear_ns = start_ns;
    }
    auto master = start_master("master4");
    faults.back().clear_ns = rt::realtime_ns();
    ASSERT_TRUE(wait_for("slave.rec", SlaveStatus::kActive, faults.back().clear_ns))
        << slave->log();
    stop(*master);
    stop(*netem);
    stop(*slave);
  }
  const Recording slave = read_recording(path("slave.rec"));
  EXPECT_EQ(slave.stop, ReadStop::kEndOfFile);
  expect_safe_through(slave, faults);
  expect_slave_recording_complete(slave);
  expect_nothing_left_behind();
}

TEST_F(FaultTest, KillMinus9OfNetemAtRandomInstants) {
  std::vector<Fault> faults;
  {
    auto slave = start_slave("slave");
    auto master = start_master("master");
    for (unsigned seed = 11; seed <= 12; ++seed) {
      auto netem = start_netem("netem" + std::to_string(seed));
      const std::int64_t start_ns = rt::realtime_ns();
      if (!faults.empty()) faults.back().clear_ns = start_ns;
      const std::int64_t kill_ns = kill_at_random(*netem, seed, "slave.rec", start_ns);
      ASSERT_FALSE(HasFailure()) << slave->log() << master->log();
      ASSERT_TRUE(wait_for("slave.rec", SlaveStatus::kSafeHold, kill_ns)) << slave->log();
      faults.push_back({"kill -9 netem, seed " + std::to_string(seed), kill_ns, 0});
    }
    auto netem = start_netem("netem-last");
    faults.back().clear_ns = rt::realtime_ns();
    ASSERT_TRUE(wait_for("slave.rec", SlaveStatus::kActive, faults.back().clear_ns))
        << slave->log() << netem->log();
    stop(*master);
    stop(*netem);
    stop(*slave);
  }
  expect_sound_run(faults);
}

// The master reports the slave lost on its own deadline and back when a new
// slave answers; the new slave starts held and goes ACTIVE.
TEST_F(FaultTest, KillMinus9OfTheSlaveAtRandomInstants) {
  std::vector<std::int64_t> kills;
  {
    auto netem = start_netem("netem");
    auto master = start_master("master");
    for (unsigned seed = 21; seed <= 22; ++seed) {
      const std::string name = "slave" + std::to_string(seed);
      auto slave = start_slave(name);
      kills.push_back(kill_at_random(*slave, seed, name + ".rec", 0));
      ASSERT_FALSE(HasFailure()) << netem->log() << master->log();
      std::this_thread::sleep_for(milliseconds(500));
      const Recording killed = read_recording(path(name + ".rec"));
      expect_slave_recording_complete(killed, kills.back());
      expect_safe_through(killed, {});
    }
    auto slave = start_slave("slave-last");
    ASSERT_TRUE(wait_for("slave-last.rec", SlaveStatus::kActive)) << slave->log();
    std::this_thread::sleep_for(milliseconds(1000));  // the master hears it for a while
    stop(*master);
    stop(*netem);
    stop(*slave);
  }
  const Recording master = read_recording(path("master.rec"));
  EXPECT_EQ(master.stop, ReadStop::kEndOfFile);
  for (std::size_t i = 0; i < kills.size(); ++i) {
    SCOPED_TRACE("kill " + std::to_string(i + 1));
    const std::int64_t next = i + 1 < kills.size() ? kills[i + 1] : INT64_MAX;
    std::int64_t last_state_ns = 0;
    for (const ReceivedStateEntry& s : master.states_received) {
      if (s.accepted && s.reception_stamp_ns < kills[i] + kWriterLagNs) {
        last_state_ns = std::max(last_state_ns, s.reception_stamp_ns);
      }
    }
    const EventEntry* lost = nullptr;
    const EventEntry* back = nullptr;
    for (const EventEntry& e : master.events) {
      if (lost == nullptr && e.kind == EventKind::kPeerLost && e.stamp_ns > last_state_ns) {
        lost = &e;
      }
      if (lost != nullptr && back == nullptr && e.kind == EventKind::kPeerMatched &&
          e.stamp_ns > lost->stamp_ns && e.stamp_ns < next) {
        back = &e;
      }
    }
    ASSERT_NE(lost, nullptr);
    const double after_s = static_cast<double>(lost->stamp_ns - last_state_ns) * 1e-9;
    std::cout << "slave lost reported " << after_s * 1e3 << " ms after its last state\n";
    EXPECT_LE(after_s, scenario_.safety.command_timeout_s + 2 * scenario_.simulation.step_s);
    EXPECT_NE(back, nullptr) << "the master never saw the restarted slave";
  }
  // The master acts on the last slave's states, not the killed ones' old seqs.
  std::size_t accepted_after_last_kill = 0;
  for (const ReceivedStateEntry& s : master.states_received) {
    accepted_after_last_kill += s.accepted && s.reception_stamp_ns > kills.back() ? 1 : 0;
  }
  EXPECT_GT(accepted_after_last_kill, 500u);
  expect_nothing_left_behind();
}

TEST_F(FaultTest, SigstopOfTheMasterForHalfASecond) {
  std::vector<Fault> faults;
  {
    auto slave = start_slave("slave");
    auto netem = start_netem("netem");
    auto master = start_master("master");
    for (unsigned seed = 31; seed <= 32; ++seed) {
      ASSERT_TRUE(
          wait_for("slave.rec", SlaveStatus::kActive, faults.empty() ? 0 : faults.back().clear_ns))
          << slave->log() << netem->log() << master->log();
      std::this_thread::sleep_for(random_delay(seed));
      master->signal(SIGSTOP);
      const std::int64_t stop_ns = rt::realtime_ns();
      std::this_thread::sleep_for(milliseconds(500));
      master->signal(SIGCONT);
      faults.push_back(
          {"SIGSTOP master 0.5 s, seed " + std::to_string(seed), stop_ns, rt::realtime_ns()});
      // The master's own stall: the fault under test, no evidence of a slow machine.
      note_injected_pause("master.rec", stop_ns, faults.back().clear_ns, faults.back().what);
    }
    ASSERT_TRUE(wait_for("slave.rec", SlaveStatus::kActive, faults.back().clear_ns))
        << slave->log();
    stop(*master);
    stop(*netem);
    stop(*slave);
  }
  expect_sound_run(faults);
}

// netem switches to 100 % loss both ways at run time (SIGUSR1 re-reads its
// config), and back after 1 s.
TEST_F(FaultTest, OneSecondOfHundredPercentLossAtRunTime) {
  std::vector<Fault> faults;
  {
    auto slave = start_slave("slave");
    auto netem = start_netem("netem");
    auto master = start_master("master");
    ASSERT_TRUE(wait_for("slave.rec", SlaveStatus::kActive))
        << slave->log() << netem->log() << master->log();
    std::this_thread::sleep_for(random_delay(41));
    write_link(std::string(kDelay) + " loss 100%");
    netem->signal(SIGUSR1);
    const std::int64_t loss_ns = rt::realtime_ns();
    std::this_thread::sleep_for(milliseconds(1000));
    write_link(kDelay);
    netem->signal(SIGUSR1);
    faults.push_back({"1 s of 100 % loss", loss_ns, rt::realtime_ns()});
    ASSERT_TRUE(wait_for("slave.rec", SlaveStatus::kActive, faults.back().clear_ns))
        << slave->log() << netem->log();
    stop(*master);
    stop(*netem);
    EXPECT_NE(netem->log().find("SIGUSR1: new specs"), std::string::npos) << netem->log();
    stop(*slave);
  }
  expect_sound_run(faults);
  const Recording master = read_recording(path("master.rec"));
  bool lost = false;
  for (const EventEntry& e : master.events) {
    lost = lost || (e.kind == EventKind::kPeerLost && e.stamp_ns > faults[0].inject_ns);
  }
  EXPECT_TRUE(lost) << "the master did not notice the silent slave";
}

}  // namespace
}  // namespace ffteleop
