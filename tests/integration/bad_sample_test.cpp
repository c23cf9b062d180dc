// Bad samples on ffteleop/command: this test is the publisher. Into a valid
// 1 kHz stream (0.3 N) it slips NaN, ±Inf, ±1e9 N, derivatives of ±1e308,
// repeated, old, zero, negative and far-jumping seqs, stamps 10 s old and
// ahead, a sample with no stream id and one of a second stream, then bursts
// at 100 kHz, first valid commands, then NaNs; then it pauses 100 ms (the
// slave holds) and sends a repeated, an old and a replayed run of seqs. The
// real ffteleop-slave must apply none of the bad ones, record each with its
// reason, keep its 1 ms period through the bursts, stay ACTIVE while valid
// commands keep coming, and hold safely when only bad ones do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <thread>

#include "common/core/safety/sample_validator.hpp"
#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "common/edge/rt/realtime.hpp"
#include "tests/dds/test_domain.hpp"
#include "tests/integration/live_fixture.hpp"
#include "tests/support/child_process.hpp"

namespace ffteleop {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using std::chrono::steady_clock;
using testing::ChildProcess;

constexpr double kGoodForce_n = 0.3;
constexpr double kBadForce_n = 0.7;  // finite, in range: applied, it would show
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kStream = 0x5eed'0001;
constexpr std::uint64_t kSecondStream = 0x5eed'0002;

struct BadKind {
  const char* name;
  RejectReason expected;
  // Makes the bad sample from the next valid one.
  void (*spoil)(ForceCommand& c, std::uint64_t last_valid_seq);
};

const BadKind kBadKinds[] = {
    {"NaN force", RejectReason::kNonFinite,
     [](ForceCommand& c, std::uint64_t) { c.force_n = NAN; }},
    {"+Inf force", RejectReason::kNonFinite,
     [](ForceCommand& c, std::uint64_t) { c.force_n = kInf; }},
    {"-Inf force", RejectReason::kNonFinite,
     [](ForceCommand& c, std::uint64_t) { c.force_n = -kInf; }},
    {"NaN dF/dt", RejectReason::kNonFinite,
     [](ForceCommand& c, std::uint64_t) { c.force_dot_nps = NAN; }},
    {"Inf d2F/dt2", RejectReason::kNonFinite,
     [](ForceCommand& c, std::uint64_t) { c.force_ddot_nps2 = kInf; }},
    {"1e9 N", RejectReason::kOutOfRange, [](ForceCommand& c, std::uint64_t) { c.force_n = 1e9; }},
    {"-1e9 N", RejectReason::kOutOfRange, [](ForceCommand& c, std::uint64_t) { c.force_n = -1e9; }},
    {"repeated seq", RejectReason::kOldOrDuplicateSeq,
     [](ForceCommand& c, std::uint64_t last) {
       c.seq = last;
       c.force_n = kBadForce_n;
     }},
    {"old seq", RejectReason::kOldOrDuplicateSeq,
     [](ForceCommand& c, std::uint64_t last) {
       c.seq = last - 10;
       c.force_n = kBadForce_n;
     }},
    {"seq 0", RejectReason::kOldOrDuplicateSeq,
     [](ForceCommand& c, std::uint64_t) {
       c.seq = 0;
       c.force_n = kBadForce_n;
     }},
    {"negative seq", RejectReason::kSeqOutOfRange,
     [](ForceCommand& c, std::uint64_t) {
       c.seq = static_cast<std::uint64_t>(std::int64_t{-3});
       c.force_n = kBadForce_n;
     }},
    {"seq jump 1e9", RejectReason::kSeqOutOfRange,
     [](ForceCommand& c, std::uint64_t last) {
       c.seq = last + 1'000'000'000;
       c.force_n = kBadForce_n;
     }},
    {"stamp 10 s old", RejectReason::kStaleStamp,
     [](ForceCommand& c, std::uint64_t) {
       c.stamp_ns -= 10'000'000'000;
       c.force_n = kBadForce_n;
     }},
    {"stamp 10 s ahead", RejectReason::kStaleStamp,
     [](ForceCommand& c, std::uint64_t) {
       c.stamp_ns += 10'000'000'000;
       c.force_n = kBadForce_n;
     }},
    // Finite, but EXACT filtering multiplies them into inf and NaN.
    {"dF/dt 1e308", RejectReason::kOutOfRange,
     [](ForceCommand& c, std::uint64_t) {
       c.force_n = 0.0005;
       c.force_dot_nps = 1e308;
     }},
    {"d2F/dt2 -1e308", RejectReason::kOutOfRange,
     [](ForceCommand& c, std::uint64_t) {
       c.force_n = 0.0005;
       c.force_ddot_nps2 = -1e308;
     }},
    {"no stream id", RejectReason::kOutOfRange,
     [](ForceCommand& c, std::uint64_t) {
       c.stream_id = 0;
       c.force_n = kBadForce_n;
     }},
    // The passivity layer's fields (docs/passivity.md, "Energy on the wire").
    {"NaN energy", RejectReason::kNonFinite,
     [](ForceCommand& c, std::uint64_t) {
       c.energy_in_j = NAN;
       c.force_n = kBadForce_n;
     }},
    {"negative energy", RejectReason::kOutOfRange,
     [](ForceCommand& c, std::uint64_t) {
       c.energy_in_j = -1.0;
       c.force_n = kBadForce_n;
     }},
    {"Inf wave", RejectReason::kNonFinite,
     [](ForceCommand& c, std::uint64_t) {
       c.wave_sqrt_w = kInf;
       c.force_n = kBadForce_n;
     }},
    {"second stream, higher seq", RejectReason::kOtherStream,
     [](ForceCommand& c, std::uint64_t last) {
       c.stream_id = kSecondStream;
       c.seq = last + 100;
       c.force_n = kBadForce_n;
     }},
};

struct SentBad {
  const BadKind* kind;
  std::int64_t stamp_ns;  // unique per sample: finds it in the slave's recording
};

// A time window of the run, for the loop-period checks.
struct Window {
  std::int64_t begin_ns = 0;
  std::int64_t end_ns = 0;
};

class BadSampleTest : public testing::LiveFixture {
 protected:
  BadSampleTest() : LiveFixture("ffteleop_bad_sample_") {}

  ForceCommand next_valid() {
    ForceCommand c;
    c.stream_id = kStream;
    c.seq = ++seq_;
    c.stamp_ns = rt::realtime_ns();
    c.force_n = kGoodForce_n;
    return c;
  }
  // Commands of our stream with seqs first..last at 1 kHz, at the bad force.
  void send_seqs(dds::CommandWriter& writer, std::uint64_t first, std::uint64_t last) {
    auto t = steady_clock::now();
    for (std::uint64_t seq = first; seq <= last; ++seq, t += milliseconds(1)) {
      ForceCommand c = next_valid();
      --seq_;
      c.seq = seq;
      c.force_n = kBadForce_n;
      ASSERT_TRUE(writer.write(c));
      std::this_thread::sleep_until(t + milliseconds(1));
    }
  }
  // Valid commands at 1 kHz for `duration`.
  void send_valid(dds::CommandWriter& writer, milliseconds duration) {
    const auto end = steady_clock::now() + duration;
    for (auto t = steady_clock::now(); t < end; t += milliseconds(1)) {
      ASSERT_TRUE(writer.write(next_valid()));
      std::this_thread::sleep_until(t + milliseconds(1));
    }
  }
  // Samples from `make` every 10 µs (100 kHz) for `duration`; returns how many.
  template <typename Make>
  std::size_t burst(dds::CommandWriter& writer, milliseconds duration, Make make, Window& window) {
    window.begin_ns = rt::realtime_ns();
    const auto start = steady_clock::now();
    const auto end = start + duration;
    std::size_t n = 0;
    for (auto t = start; t < end; t += microseconds(10), ++n) {
      while (steady_clock::now() < t) {
      }
      writer.write(make());
    }
    window.end_ns = rt::realtime_ns();
    return n;
  }

  std::uint64_t seq_ = 0;
  dds::testing::TestDomain domain_;
};

// |period − 1 ms| of the slave's steps inside `w`: {mean period, p99 error, steps}.
struct PeriodStats {
  double mean_ms = 0;
  double p99_error_ms = 0;
  std::size_t steps = 0;
};
PeriodStats loop_period(const Recording& r, const Window& w) {
  std::vector<double> periods_ms;
  for (std::size_t k = 1; k < r.slave_steps.size(); ++k) {
    if (r.slave_steps[k - 1].stamp_ns < w.begin_ns || r.slave_steps[k].stamp_ns > w.end_ns) {
      continue;
    }
    periods_ms.push_back(
        static_cast<double>(r.slave_steps[k].stamp_ns - r.slave_steps[k - 1].stamp_ns) * 1e-6);
  }
  PeriodStats s;
  s.steps = periods_ms.size();
  if (periods_ms.empty()) return s;
  for (double p : periods_ms) s.mean_ms += p / static_cast<double>(periods_ms.size());
  std::vector<double> errors;
  for (double p : periods_ms) errors.push_back(std::abs(p - 1.0));
  std::sort(errors.begin(), errors.end());
  s.p99_error_ms = errors[static_cast<std::size_t>(0.99 * static_cast<double>(errors.size() - 1))];
  return s;
}

TEST_F(BadSampleTest, TheSlaveAppliesNoneCountsEachAndKeepsItsPeriod) {
  std::vector<SentBad> sent_bad;
  Window valid_burst, nan_burst, after_bad, replays;
  std::size_t valid_burst_n = 0, nan_burst_n = 0;
  {
    // Stale stamps are checked only when an age limit is set (clocks of
    // separate hosts may differ); here both sides share one clock.
    ChildProcess slave(
        {FFTELEOP_SLAVE, "--rt", "--controller", "tuning", "--domain", std::to_string(domain_.id()),
         "--record", path("slave.rec"), "--set", "safety.max_command_age_s=1"},
        path("slave.log"));
    dds::Participant participant({domain_.id(), "", "", "bad-sample-publisher", {}});
    dds::CommandWriter writer(participant);
    ASSERT_TRUE(writer.wait_for_match(milliseconds(20000))) << slave.log();

    send_valid(writer, milliseconds(1500));  // ACTIVE by now: checked below, from the recording

    // Each bad sample 2 ms after a valid one and 3 ms before the next: the
    // slave's reader keeps only the newest sample (KEEP_LAST 1), and its 1 ms
    // loop must see each one.
    after_bad.begin_ns = rt::realtime_ns();
    for (int round = 0; round < 3; ++round) {
      for (const BadKind& kind : kBadKinds) {
        send_valid(writer, milliseconds(5));
        std::this_thread::sleep_for(milliseconds(1));
        ForceCommand bad = next_valid();
        --seq_;  // the bad sample does not use up the next valid seq
        kind.spoil(bad, seq_);
        ASSERT_TRUE(writer.write(bad));
        sent_bad.push_back({&kind, bad.stamp_ns});
        std::this_thread::sleep_for(milliseconds(3));
      }
    }
    send_valid(writer, milliseconds(200));
    valid_burst_n = burst(
        writer, milliseconds(500), [&] { return next_valid(); }, valid_burst);
    send_valid(writer, milliseconds(300));
    after_bad.end_ns = rt::realtime_ns();
    nan_burst_n = burst(
        writer, milliseconds(300),
        [&] {
          ForceCommand c = next_valid();
          c.force_n = NAN;
          return c;
        },
        nan_burst);
    send_valid(writer, milliseconds(1000));

    // A forced hold (100 ms of silence), then a repeated, an old and a
    // replayed run of this stream's seqs: each refused, the slave held.
    std::this_thread::sleep_for(milliseconds(100));
    replays.begin_ns = rt::realtime_ns();
    const std::uint64_t last = seq_;
    for (int i = 0; i < 50; ++i) send_seqs(writer, last, last);  // repeated
    send_seqs(writer, last - 100, last - 51);                    // old
    send_seqs(writer, 1, 50);                                    // replayed from the start
    replays.end_ns = rt::realtime_ns();
    send_valid(writer, milliseconds(500));
    slave.signal(SIGTERM);
    ASSERT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();
    std::cout << "slave: " << slave.log();
  }
  const Recording r = read_recording(path("slave.rec"));
  ASSERT_EQ(r.stop, ReadStop::kEndOfFile) << r.stop_detail;

  // Each bad sample reached the slave and was refused for its own reason.
  std::map<std::int64_t, const ReceivedCommandEntry*> received_by_stamp;
  for (const ReceivedCommandEntry& c : r.commands_received)
    received_by_stamp[c.command.stamp_ns] = &c;
  std::map<std::string, int> refused;
  for (const SentBad& b : sent_bad) {
    SCOPED_TRACE(b.kind->name);
    const auto it = received_by_stamp.find(b.stamp_ns);
    ASSERT_NE(it, received_by_stamp.end()) << "never reached the slave";
    EXPECT_FALSE(it->second->accepted);
    EXPECT_EQ(it->second->reject_reason, b.kind->expected)
        << reject_reason_name(it->second->reject_reason);
    ++refused[b.kind->name];
  }
  std::cout << "bad samples sent and refused:";
  for (const auto& [name, n] : refused) std::cout << " " << name << " " << n << ";";
  std::cout << "\n";

  // None was applied: every applied command is a scaled 0.3 N with zero rates.
  for (const SlaveStepEntry& s : r.slave_steps) {
    ASSERT_TRUE(std::isfinite(s.applied.force_n) && std::isfinite(s.applied.force_dot_nps) &&
                std::isfinite(s.applied.force_ddot_nps2));
    ASSERT_NEAR(s.applied.force_n, kGoodForce_n * s.hold_factor, 1e-12) << s.stamp_ns;
    ASSERT_EQ(s.applied.force_dot_nps, 0.0);
    ASSERT_LE(std::abs(s.out.control_force_n), scenario_.actuator.max_abs_force_n);
  }

  // The counts are in the recording, as events and per sample.
  std::array<std::size_t, kRejectReasonCount> events{};
  for (const EventEntry& e : r.events) {
    if (e.kind == EventKind::kSampleRejected) ++events[static_cast<std::size_t>(e.value)];
  }
  for (const BadKind& kind : kBadKinds) {
    EXPECT_GE(events[static_cast<std::size_t>(kind.expected)], 3u) << kind.name;
  }

  // Valid commands kept it ACTIVE through the bad samples and the valid burst.
  for (const SlaveStepEntry& s : r.slave_steps) {
    if (s.stamp_ns > after_bad.begin_ns && s.stamp_ns < after_bad.end_ns) {
      ASSERT_EQ(s.status, SlaveStatus::kActive)
          << "held " << static_cast<double>(s.stamp_ns - after_bad.begin_ns) * 1e-6
          << " ms after the bad samples began; the valid burst was "
          << static_cast<double>(valid_burst.begin_ns - after_bad.begin_ns) * 1e-6 << " to "
          << static_cast<double>(valid_burst.end_ns - after_bad.begin_ns) * 1e-6 << " ms";
    }
  }
  // NaNs alone: held, then ACTIVE again on valid commands.
  bool held = false, back = false;
  for (const SlaveStepEntry& s : r.slave_steps) {
    held = held || (s.stamp_ns > nan_burst.begin_ns && s.stamp_ns < nan_burst.end_ns &&
                    s.status == SlaveStatus::kSafeHold);
    back = back || (held && s.stamp_ns > nan_burst.end_ns && s.status == SlaveStatus::kActive);
  }
  EXPECT_TRUE(held) << "NaN-only commands did not hold the slave";
  EXPECT_TRUE(back);

  // After the forced hold: every repeated, old and replayed seq refused as
  // old, the slave held throughout, and ACTIVE again on the stream's new seqs.
  std::size_t replayed = 0;
  for (const ReceivedCommandEntry& c : r.commands_received) {
    if (c.reception_stamp_ns < replays.begin_ns || c.reception_stamp_ns > replays.end_ns) continue;
    ++replayed;
    EXPECT_FALSE(c.accepted) << "seq " << c.command.seq;
    EXPECT_EQ(c.reject_reason, RejectReason::kOldOrDuplicateSeq) << "seq " << c.command.seq;
  }
  EXPECT_GE(replayed, 100u) << "the replayed runs did not reach the slave";
  bool active_after = false;
  for (const SlaveStepEntry& s : r.slave_steps) {
    if (s.stamp_ns > replays.begin_ns && s.stamp_ns < replays.end_ns) {
      ASSERT_EQ(s.status, SlaveStatus::kSafeHold)
          << static_cast<double>(s.stamp_ns - replays.begin_ns) * 1e-6 << " ms into the replays";
    }
    active_after =
        active_after || (s.stamp_ns > replays.end_ns && s.status == SlaveStatus::kActive);
  }
  EXPECT_TRUE(active_after) << "the stream's new seqs did not bring the slave back";
  std::cout << "after the forced hold: " << replayed
            << " repeated, old or replayed samples refused\n";

  // The loop kept its period through both bursts.
  for (const auto& [name, w, n] : {std::tuple{"valid burst", valid_burst, valid_burst_n},
                                   std::tuple{"NaN burst", nan_burst, nan_burst_n}}) {
    const double rate_khz =
        static_cast<double>(n) / (static_cast<double>(w.end_ns - w.begin_ns) * 1e-6);
    const PeriodStats p = loop_period(r, w);
    std::cout << name << ": " << n << " samples at " << rate_khz << " kHz; slave period mean "
              << p.mean_ms << " ms, p99 |error| " << p.p99_error_ms << " ms over " << p.steps
              << " steps\n";
    // One writer thread reaches 100 kHz on a quiet machine; a loaded one gets
    // less, but still many samples per slave period.
    EXPECT_GT(rate_khz, 10.0) << name << ": the publisher could not burst";
    EXPECT_NEAR(p.mean_ms, 1.0, 0.02) << name;
    EXPECT_LT(p.p99_error_ms, 0.5) << name;
  }
  EXPECT_TRUE(processes_left_behind().empty());
}

}  // namespace
}  // namespace ffteleop
