// No heap allocation on the 1 kHz path (docs/realtime.md): after a warm-up,
// the calling thread allocates nothing in
//   * SlaveSystem::output / step / diagnostics, for every registered controller
//     and both presets;
//   * SlaveSite::tick / advance (what the live slave's loop runs), with
//     accepted, rejected and unreadable commands and a silence into safe hold;
//   * the recorder's pushes (RecordingWriter command_received, state_sent,
//     slave_step, command_sent, state_received, event);
//   * EventMonitor's loop calls and the NoticeQueue's pushes.
// Counted with replaced operator new and malloc (tests/support/alloc_counter):
// only this thread's allocations, so the recorder's and the notice queue's own
// threads are free to allocate. No timing is asserted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <filesystem>
#include <span>
#include <string>
#include <thread>

#include "common/core/control/controller_registry.hpp"
#include "common/core/link/link_layers.hpp"
#include "common/core/sim/slave_system.hpp"
#include "common/core/site/slave_site.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/live/event_monitor.hpp"
#include "common/edge/live/notice_queue.hpp"
#include "common/edge/record/recording_writer.hpp"
#include "tests/support/alloc_counter.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;
using testing::AllocationCounter;

constexpr int kWarmup = 200;
constexpr int kCounted = 2000;
constexpr double kDt = 1e-3;

// A command that keeps every code path busy: a ramp into contact and back.
ForceCommand command_at(int k) {
  ForceCommand c;
  c.seq = static_cast<std::uint64_t>(k + 1);
  c.stamp_ns = 1'000'000LL * k;
  const double t = k * kDt;
  c.force_n = 0.01 * std::sin(2.0 * t) + 0.01;
  c.force_dot_nps = 0.02 * std::cos(2.0 * t);
  c.force_ddot_nps2 = -0.04 * std::sin(2.0 * t);
  c.phase = k % 1000 < 500 ? OperatorPhase::kMove : OperatorPhase::kPush;
  c.stream_id = 7;
  return c;
}

// Keeps the compiler from eliding an allocation it can see is unused.
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

#define SKIP_WITHOUT_HOOKS()                                                       \
  if (!AllocationCounter::available()) {                                           \
    GTEST_SKIP() << "allocation hooks are off under a sanitizer (it owns malloc)"; \
  }

TEST(NoAllocTest, TheCounterSeesAllocationsOnThisThreadOnly) {
  SKIP_WITHOUT_HOOKS();
  {
    AllocationCounter counter;
    auto* p = new std::string(100, 'x');  // the object and its buffer
    escape(p);
    delete p;
    void* m = std::malloc(64);
    escape(m);
    std::free(m);
    Eigen::VectorXd v(17);  // Eigen allocates with malloc
    escape(v.data());
    EXPECT_GE(counter.count(), 4);
  }
  AllocationCounter counter;
  std::thread other([] { std::string s(100, 'y'); });
  other.join();
  // std::thread's own state is allocated here, the string on the other thread.
  const std::int64_t after_thread = counter.count();
  EXPECT_LE(after_thread, 2);
}

class SlaveSystemNoAlloc : public ::testing::TestWithParam<std::string> {};

TEST_P(SlaveSystemNoAlloc, OutputStepAndDiagnosticsOfEveryController) {
  SKIP_WITHOUT_HOOKS();
  const Scenario scenario = preset_scenario(GetParam());
  for (const ControllerEntry& entry : controller_registry().entries()) {
    SCOPED_TRACE(std::string(entry.name));
    SlaveSystem slave(scenario, entry.make(scenario));
    double sink = 0.0;
    for (int k = 0; k < kWarmup; ++k) {
      const ForceCommand c = command_at(k);
      sink += slave.output(c).control_force_n;
      for (double d : slave.diagnostics(c)) sink += d;
      slave.step(c, kDt);
    }
    std::int64_t allocations = 0;
    {
      AllocationCounter counter;
      for (int k = kWarmup; k < kWarmup + kCounted; ++k) {
        const ForceCommand c = command_at(k);
        const SlaveOutput out = slave.output(c);
        sink += out.control_force_n + (is_finite(out) ? 0.0 : 1.0);
        for (double d : slave.diagnostics(c)) sink += d;
        slave.step(c, kDt);
        // A missed tick integrates a second step with the same command.
        if (k % 97 == 0) slave.step(c, kDt);
        sink += slave.is_finite() ? 0.0 : 1.0;
      }
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0) << entry.name << ": allocations in " << kCounted << " ticks";
    escape(&sink);
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, SlaveSystemNoAlloc,
                         ::testing::Values("paper", "paper-calibrated"), [](const auto& info) {
                           std::string name = info.param;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

// Counts nothing itself: the events of a tick, as a loop's recorder would get them.
class NullSlaveEvents final : public SlaveSiteEvents {};

TEST_P(SlaveSystemNoAlloc, SlaveSiteTickAndAdvanceOfEveryController) {
  SKIP_WITHOUT_HOOKS();
  const Scenario scenario = preset_scenario(GetParam());
  for (const ControllerEntry& entry : controller_registry().entries()) {
    SCOPED_TRACE(std::string(entry.name));
    SlaveSite site(scenario, entry.make(scenario), make_slave_port(scenario), {false, 11});
    NullSlaveEvents events;
    std::array<InboundSample<ForceCommand>, 4> inbound{};
    const std::int64_t t0 = 1'700'000'000'000'000'000LL;
    double sink = 0.0;
    auto tick = [&](int k) {
      const std::int64_t now = 1'000'000LL * (k + 1);
      std::size_t n = 0;
      // Commands for 400 ticks, then 100 without (watchdog: safe hold), ...
      if (k % 500 < 400) {
        ForceCommand c = command_at(k);
        c.stamp_ns = t0 + now - 200'000;  // 0.2 ms old
        inbound[n++] = {c, true, 0};
        if (k % 50 == 0) inbound[n++] = {c, true, 0};   // a duplicate: rejected
        if (k % 70 == 0) inbound[n++] = {c, false, 9};  // unreadable: bad_enum
      }
      const SlaveTick& t =
          site.tick({now,
                     t0 + now,
                     std::span<const InboundSample<ForceCommand>>(inbound.data(), n),
                     {0, true}},
                    events);
      sink += t.state.position_m + t.hold_factor;
      for (double d : t.diagnostics) sink += d;
      site.advance(k % 97 == 0 ? 1 : 0, events);
    };
    for (int k = 0; k < kWarmup; ++k) tick(k);
    std::int64_t allocations = 0;
    {
      AllocationCounter counter;
      for (int k = kWarmup; k < kWarmup + kCounted; ++k) tick(k);
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0) << entry.name << ": allocations in " << kCounted << " ticks";
    EXPECT_GT(site.validator().rejected(RejectReason::kBadEnum), 0u);
    escape(&sink);
  }
}

class RecorderNoAlloc : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           (std::string("NoAlloc.") + info->name() + "." + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path() const { return (dir_ / "run.ffrec").string(); }
  fs::path dir_;
};

// One tick's pushes, as the slave and the master make them.
void push_tick(RecordingWriter& w, int k) {
  const ForceCommand c = command_at(k);
  w.command_received({c, c.stamp_ns + 10, c.stamp_ns + 20, true, RejectReason::kNone});
  SlaveState s;
  s.seq = c.seq;
  s.stamp_ns = c.stamp_ns + 30;
  s.command_seq = c.seq;
  w.state_sent(s);
  SlaveStepEntry step;
  step.stamp_ns = s.stamp_ns;
  step.applied = c;
  step.monotonic_ns = c.stamp_ns;
  w.slave_step(step);
  w.command_sent(c, c.stamp_ns);
  w.state_received({s, s.stamp_ns + 5, s.stamp_ns + 9, true, RejectReason::kNone});
  if (k % 100 == 0) {
    w.event(c.stamp_ns, EventKind::kLoopOverrun, 2.0,
            "a detail longer than the small-string buffer of std::string");
  }
}

TEST_F(RecorderNoAlloc, EveryPushOfTheLoops) {
  SKIP_WITHOUT_HOOKS();
  RecordingWriter w(path(), RecordingHeader{});
  for (int k = 0; k < kWarmup; ++k) push_tick(w, k);
  std::int64_t allocations = 0;
  {
    AllocationCounter counter;
    for (int k = kWarmup; k < kWarmup + kCounted; ++k) push_tick(w, k);
    allocations = counter.count();
  }
  w.close();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(w.dropped(), 0u);  // the ring held them: pushed, not refused
}

TEST_F(RecorderNoAlloc, EventMonitorAndNoticesOnTheLoopPath) {
  SKIP_WITHOUT_HOOKS();
  RecordingWriter w(path(), RecordingHeader{});
  live::NoticeQueue notices("no_alloc_test", 4096);
  EventMonitor monitor(w, "no_alloc_test", &notices);
  SlaveWatch watch(0.01);
  dds::EndpointStatus link;
  link.matched = 1;
  link.alive_writers = 1;
  SupervisorOutput hold;
  hold.status = SlaveStatus::kSafeHold;
  hold.cause = HoldCause::kTimeout;
  hold.status_changed = true;
  auto tick = [&](int k) {
    const std::int64_t now = 1'000'000LL * k;
    link.deadline_missed_total = static_cast<std::uint64_t>(k / 50);  // changes now and then
    monitor.update(now, link);
    monitor.rejected(now, RejectReason::kStaleStamp);
    monitor.rejected_on_wire(now, RejectReason::kBadEnum, "phase", 9);
    if (k % 200 == 0) monitor.status_changed(now, hold);
    if (k % 500 == 0) monitor.fault(now, "non-finite controller output: controller diverged");
    // Fresh states, then silence (lost, with its "no state for N ms"), then back.
    const bool fresh = k % 300 < 100;
    watch.update(now, now, fresh, link, monitor);
    watch.slave_status(now, k % 400 < 200 ? SlaveStatus::kActive : SlaveStatus::kSafeHold, monitor);
    if (k % 250 == 0) notices.pushf("tick %d: %s %.3f", k, "value", 0.5 * k);
  };
  for (int k = 0; k < kWarmup; ++k) tick(k);
  notices.flush();
  std::int64_t allocations = 0;
  {
    AllocationCounter counter;
    for (int k = kWarmup; k < kWarmup + 1000; ++k) tick(k);
    allocations = counter.count();
  }
  notices.stop();
  w.close();
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace ffteleop
