#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/core/safety/safety_supervisor.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/edge/rt/stream_id.hpp"

namespace ffteleop {
namespace {

constexpr std::int64_t kMs = 1'000'000;

class Supervisor : public ::testing::Test {
 protected:
  SupervisorOutput tick(bool accepted, bool alive = true) {
    now_ += kMs;
    return supervisor_.update({now_, accepted, deadline_total_, alive, force_n_});
  }
  SupervisorOutput activate() {
    SupervisorOutput out;
    for (int i = 0; i < params_.fresh_commands_to_resume; ++i) out = tick(true);
    return out;
  }
  void ramp_up() {
    for (int i = 0; i < 1000; ++i) tick(true);
  }
  SafetyParams params_;
  SafetySupervisor supervisor_{params_};
  std::int64_t now_ = 0;
  std::uint64_t deadline_total_ = 0;
  double force_n_ = 0.3;  // the last accepted command: large enough to be ramped
};

TEST_F(Supervisor, StartsInSafeHoldUntilEnoughFreshCommands) {
  EXPECT_EQ(tick(false).status, SlaveStatus::kSafeHold);
  EXPECT_EQ(tick(false).cause, HoldCause::kNeverReceived);
  for (int i = 0; i < params_.fresh_commands_to_resume - 1; ++i) {
    EXPECT_EQ(tick(true).status, SlaveStatus::kSafeHold);
  }
  const SupervisorOutput out = tick(true);
  EXPECT_EQ(out.status, SlaveStatus::kActive);
  EXPECT_TRUE(out.status_changed);
  // Every activation ramps, the first one too (a restarted slave's is a first).
  EXPECT_NEAR(out.hold_factor, 0.001 / params_.resume_ramp_s, 1e-12);
}

// ... unless the whole step is negligible, as at the start of a paper run.
TEST_F(Supervisor, ActivatesWithoutARampWhenTheStepIsBelowTheBound) {
  force_n_ = 0.0004;
  EXPECT_EQ(activate().hold_factor, 1.0);
}

TEST_F(Supervisor, TimeoutEntersSafeHoldAndRampsTheCommandDownWithoutAStep) {
  activate();
  ramp_up();
  const int timeout_ms = static_cast<int>(params_.command_timeout_s * 1000);
  SupervisorOutput out;
  for (int i = 0; i < timeout_ms; ++i) {
    out = tick(false);
    ASSERT_EQ(out.status, SlaveStatus::kActive) << i;
  }
  out = tick(false);
  EXPECT_EQ(out.status, SlaveStatus::kSafeHold);
  EXPECT_EQ(out.cause, HoldCause::kTimeout);
  double previous = out.hold_factor;
  EXPECT_NEAR(previous, 1.0 - 0.001 / params_.hold_ramp_s, 1e-12);
  int steps = 0;
  while (out.hold_factor > 0.0 && steps < 10000) {
    out = tick(false);
    EXPECT_LE(previous - out.hold_factor, 0.001 / params_.hold_ramp_s + 1e-12);  // a ramp
    previous = out.hold_factor;
    ++steps;
  }
  EXPECT_NEAR(steps + 1, params_.hold_ramp_s / 0.001, 2);
}

TEST_F(Supervisor, DeadlineMissesInARowEnterSafeHold) {
  activate();
  deadline_total_ += 1;
  EXPECT_EQ(tick(false).status, SlaveStatus::kActive);  // one miss: a VM hiccup
  deadline_total_ += 1;
  const SupervisorOutput out = tick(false);
  EXPECT_EQ(out.status, SlaveStatus::kSafeHold);
  EXPECT_EQ(out.cause, HoldCause::kDeadline);
}

TEST_F(Supervisor, AFreshCommandResetsTheDeadlineCount) {
  activate();
  deadline_total_ += 1;
  tick(false);
  tick(true);
  deadline_total_ += 1;
  EXPECT_EQ(tick(false).status, SlaveStatus::kActive);
}

TEST_F(Supervisor, LivelinessLossEntersSafeHoldAtOnce) {
  activate();
  const SupervisorOutput out = tick(true, /*alive=*/false);
  EXPECT_EQ(out.status, SlaveStatus::kSafeHold);
  EXPECT_EQ(out.cause, HoldCause::kLiveliness);
}

TEST_F(Supervisor, ResumesAfterFreshCommandsAndRampsBackUp) {
  activate();
  for (int i = 0; i < 100; ++i) tick(false);
  const double held = tick(false).hold_factor;
  ASSERT_LT(held, 1.0);
  SupervisorOutput out = activate();
  EXPECT_EQ(out.status, SlaveStatus::kActive);
  EXPECT_LT(out.hold_factor, 1.0);  // ramping, not a step
  for (int i = 0; i < 1000; ++i) out = tick(true);
  EXPECT_EQ(out.hold_factor, 1.0);
}

TEST_F(Supervisor, AGapBreaksTheRunOfFreshCommands) {
  for (int i = 0; i < params_.fresh_commands_to_resume - 1; ++i) tick(true);
  for (int i = 0; i < 30; ++i) tick(false);  // longer than the timeout
  EXPECT_EQ(tick(true).status, SlaveStatus::kSafeHold);
}

// "In a row" means it: a gap longer than resume_max_gap_s (5 ms), though
// shorter than the timeout, starts the run again.
TEST_F(Supervisor, AGapWithinTheResumeRunStartsItAgain) {
  for (int i = 0; i < params_.fresh_commands_to_resume - 1; ++i) tick(true);
  for (int i = 0; i < 6; ++i) tick(false);
  for (int i = 0; i < params_.fresh_commands_to_resume - 1; ++i) {
    EXPECT_EQ(tick(true).status, SlaveStatus::kSafeHold) << i;
  }
  EXPECT_EQ(tick(true).status, SlaveStatus::kActive);
}

// The run is counted while held only, so hours of ACTIVE commands neither
// overflow it nor shorten the next resume.
TEST_F(Supervisor, ALongActivePeriodDoesNotShortenTheNextResume) {
  activate();
  for (int i = 0; i < 200'000; ++i) tick(true);
  for (int i = 0; i < 30; ++i) tick(false);
  ASSERT_EQ(tick(false).status, SlaveStatus::kSafeHold);
  for (int i = 0; i < params_.fresh_commands_to_resume - 1; ++i) {
    EXPECT_EQ(tick(true).status, SlaveStatus::kSafeHold) << i;
  }
  EXPECT_EQ(tick(true).status, SlaveStatus::kActive);
}

// A loop that stalls for 0.6 s holds, but the factor moves by one bounded
// step per update: the hold ramp is never skipped in one tick.
TEST_F(Supervisor, AStalledLoopDoesNotSkipTheHoldRamp) {
  activate();
  ramp_up();
  now_ += 600 * kMs;
  const SupervisorOutput out = tick(false);
  EXPECT_EQ(out.status, SlaveStatus::kSafeHold);
  EXPECT_GE(out.hold_factor, 1.0 - kMaxRampStepS / params_.hold_ramp_s - 1e-12);
}

// The slave's receive path on virtual time: validator and supervisor as the
// live loop uses them, one call per 1 ms period.
class SlaveLoop : public ::testing::Test {
 protected:
  static constexpr std::uint64_t kA = 0xA;
  static constexpr std::uint64_t kB = 0xB;

  static ForceCommand command(std::uint64_t stream, std::uint64_t seq, double force_n = 0.3) {
    ForceCommand c;
    c.stream_id = stream;
    c.seq = seq;
    c.force_n = force_n;
    return c;
  }
  // One period receiving `received`, oldest first; returns the output.
  SupervisorOutput period(std::initializer_list<ForceCommand> received = {}) {
    now_ += kMs;
    bool accepted = false;
    for (const ForceCommand& c : received) {
      const RejectReason r = validator_.check(c, now_, now_);
      if (r == RejectReason::kNone) {
        newest_ = c;
        accepted = true;
      }
    }
    return supervisor_.update({now_, accepted, 0, true, newest_.force_n});
  }
  // Stream `stream` sends seq first..last, one per period.
  SupervisorOutput send(std::uint64_t stream, std::uint64_t first, std::uint64_t last) {
    SupervisorOutput out;
    for (std::uint64_t seq = first; seq <= last; ++seq) out = period({command(stream, seq)});
    return out;
  }
  SupervisorOutput pause_ms(int ms) {
    SupervisorOutput out;
    for (int i = 0; i < ms; ++i) out = period();
    return out;
  }
  // A running master, then 100 ms of silence: the slave is held.
  void run_then_hold() {
    ASSERT_EQ(send(kA, 1, 1000).status, SlaveStatus::kActive);
    ASSERT_EQ(pause_ms(100).status, SlaveStatus::kSafeHold);
  }

  SafetyParams params_;
  CommandValidator validator_{params_};
  SafetySupervisor supervisor_{params_};
  ForceCommand newest_;
  std::int64_t now_ = 1'000 * kMs;
};

TEST_F(SlaveLoop, AfterAHoldAReplayOfTheStreamIsRefused) {
  run_then_hold();
  const SupervisorOutput out = send(kA, 500, 600);
  EXPECT_EQ(out.status, SlaveStatus::kSafeHold);
  EXPECT_EQ(validator_.rejected(RejectReason::kOldOrDuplicateSeq), 101u);
  EXPECT_EQ(newest_.seq, 1000u);
}

TEST_F(SlaveLoop, AfterAHoldADuplicateIsRefusedAndDoesNotResume) {
  run_then_hold();
  SupervisorOutput out;
  for (int i = 0; i < 600; ++i) out = period({command(kA, 1000)});
  EXPECT_EQ(out.status, SlaveStatus::kSafeHold);
  EXPECT_EQ(out.hold_factor, 0.0);
  EXPECT_EQ(validator_.rejected(RejectReason::kOldOrDuplicateSeq), 600u);
}

// Reordered samples never move the applied command back in time.
TEST_F(SlaveLoop, AfterAHoldReorderedSamplesNeverMoveTheCommandBack) {
  run_then_hold();
  period({command(kA, 1010, 0.1), command(kA, 1005, 0.9), command(kA, 1001, 0.9)});
  period({command(kA, 1003, 0.9)});
  EXPECT_EQ(newest_.seq, 1010u);
  EXPECT_EQ(newest_.force_n, 0.1);
  EXPECT_EQ(validator_.rejected(RejectReason::kOldOrDuplicateSeq), 3u);
  EXPECT_EQ(send(kA, 1011, 1030).status, SlaveStatus::kActive);  // the stream goes on
}

// A restarted master is a new stream: heard at once, from seq 1, and ACTIVE
// after the resume run (20 ms).
TEST_F(SlaveLoop, ANewStreamAfterAHoldIsHeardFromSeqOne) {
  run_then_hold();
  SupervisorOutput out;
  int periods = 0;
  for (std::uint64_t seq = 1; out.status != SlaveStatus::kActive && seq < 1000; ++seq, ++periods) {
    out = period({command(kB, seq)});
  }
  EXPECT_EQ(periods, params_.fresh_commands_to_resume);
  EXPECT_EQ(validator_.current_stream(), kB);
  EXPECT_EQ(validator_.rejected(RejectReason::kOldOrDuplicateSeq), 0u);
  // ... and the old stream's samples, replayed, are refused for good.
  for (int i = 0; i < 100; ++i) period();
  send(kA, 1001, 1100);  // B is silent now, but A must not go back: it goes on
  EXPECT_EQ(validator_.current_stream(), kA);
  period({command(kA, 900)});
  EXPECT_EQ(validator_.rejected(RejectReason::kOldOrDuplicateSeq), 1u);
}

// Two masters at once: the one heard first is obeyed; the other's samples,
// even with higher seqs, are refused and counted until the first is silent.
TEST_F(SlaveLoop, TwoStreamsAtOnceOnlyTheCurrentIsObeyed) {
  ASSERT_EQ(send(kA, 1, 100).status, SlaveStatus::kActive);
  for (std::uint64_t seq = 101; seq <= 1100; ++seq) {
    period({command(kB, seq + 5000, 0.9), command(kA, seq, 0.3)});
    ASSERT_EQ(newest_.stream_id, kA);
    ASSERT_EQ(newest_.force_n, 0.3);
  }
  EXPECT_EQ(validator_.rejected(RejectReason::kOtherStream), 1000u);
  // A goes silent: B is taken once A's last command is older than the timeout.
  SupervisorOutput out;
  std::uint64_t seq = 7000;
  int periods = 0;
  while (validator_.current_stream() != kB && periods < 1000) {
    out = period({command(kB, ++seq, 0.9)});
    ++periods;
  }
  EXPECT_EQ(periods, static_cast<int>(params_.command_timeout_s * 1000) + 1);
}

TEST_F(SlaveLoop, ACommandWithoutAStreamIdIsRefused) {
  EXPECT_EQ(validator_.check(command(0, 1), now_, now_), RejectReason::kOutOfRange);
}

// More streams than the tracker holds: the least recently heard is forgotten,
// never the current one.
TEST(StreamTracker, ForgetsTheLeastRecentlyHeardStreamBeyondItsCapacity) {
  StreamTracker t(0.02);
  std::int64_t now = 0;
  for (std::uint64_t id = 1; id <= StreamTracker::kCapacity + 1; ++id) {
    now += 100 * kMs;
    ASSERT_EQ(t.check(id, 10, now), RejectReason::kNone) << id;
  }
  now += 100 * kMs;
  EXPECT_EQ(t.check(2, 10, now), RejectReason::kOldOrDuplicateSeq);  // still known
  now += 100 * kMs;
  EXPECT_EQ(t.check(1, 10, now), RejectReason::kNone);  // forgotten: a new stream
  EXPECT_EQ(t.current_stream(), 1u);
}

TEST(StreamId, IsNeverZeroAndDiffersBetweenDraws) {
  const std::uint64_t a = draw_stream_id();
  const std::uint64_t b = draw_stream_id();
  EXPECT_NE(a, 0u);
  EXPECT_NE(a, b);
}

TEST(SafetySupervisorApply, ScalesForceAndDerivatives) {
  ForceCommand c;
  c.force_n = 2.0;
  c.force_dot_nps = 4.0;
  c.force_ddot_nps2 = 8.0;
  const ForceCommand s = SafetySupervisor::apply(c, 0.25);
  EXPECT_EQ(s.force_n, 0.5);
  EXPECT_EQ(s.force_dot_nps, 1.0);
  EXPECT_EQ(s.force_ddot_nps2, 2.0);
}

TEST(CommandValidator, RejectsAndCountsEachKindOfBadSample) {
  SafetyParams p;
  p.max_command_age_s = 0.5;
  CommandValidator v(p);
  const std::int64_t now = 10'000 * kMs;
  auto command = [&](std::uint64_t seq, double force, std::int64_t stamp = 10'000 * kMs) {
    ForceCommand c;
    c.stream_id = 7;
    c.seq = seq;
    c.stamp_ns = stamp;
    c.force_n = force;
    return c;
  };
  EXPECT_EQ(v.check(command(1, 0.001), now, now), RejectReason::kNone);
  EXPECT_EQ(v.check(command(2, std::nan("")), now, now), RejectReason::kNonFinite);
  EXPECT_EQ(v.check(command(3, std::numeric_limits<double>::infinity()), now, now),
            RejectReason::kNonFinite);
  EXPECT_EQ(v.check(command(4, 1e9), now, now), RejectReason::kOutOfRange);
  EXPECT_EQ(v.check(command(1, 0.001), now, now), RejectReason::kOldOrDuplicateSeq);
  EXPECT_EQ(v.check(command(0, 0.001), now, now), RejectReason::kOldOrDuplicateSeq);
  EXPECT_EQ(v.check(command(5, 0.001, now - 600 * kMs), now, now), RejectReason::kStaleStamp);
  EXPECT_EQ(v.check(command(static_cast<std::uint64_t>(-5), 0.001), now, now),
            RejectReason::kSeqOutOfRange);
  EXPECT_EQ(v.check(command(1 + kMaxSeqJump + 1, 0.001), now, now), RejectReason::kSeqOutOfRange);
  EXPECT_EQ(v.check(command(6, -0.002), now, now), RejectReason::kNone);
  EXPECT_EQ(v.check(command(6 + kMaxSeqJump, 0.001), now, now), RejectReason::kNone);
  EXPECT_EQ(v.last_accepted_seq(), 6u + kMaxSeqJump);
  EXPECT_EQ(v.rejected(RejectReason::kNone), 3u);
  EXPECT_EQ(v.rejected(RejectReason::kSeqOutOfRange), 2u);
  EXPECT_EQ(v.rejected(RejectReason::kNonFinite), 2u);
  EXPECT_EQ(v.rejected(RejectReason::kOutOfRange), 1u);
  EXPECT_EQ(v.rejected(RejectReason::kOldOrDuplicateSeq), 2u);
  EXPECT_EQ(v.rejected(RejectReason::kStaleStamp), 1u);
}

// EXACT multiplies Ḟh and F̈h by the filter gains: near 1e308 that is inf,
// and 0 · inf a NaN in eq. (21). Finite is not enough; they are bounded.
TEST(CommandValidator, RefusesHugeFiniteDerivatives) {
  SafetyParams p;
  CommandValidator v(p);
  ForceCommand c;
  c.stream_id = 7;
  c.seq = 1;
  c.force_n = 0.0005;
  c.force_dot_nps = 1e308;
  EXPECT_EQ(v.check(c, 0, 0), RejectReason::kOutOfRange);
  c.force_dot_nps = 0.0;
  c.force_ddot_nps2 = -1e308;
  EXPECT_EQ(v.check(c, 0, 0), RejectReason::kOutOfRange);
  c.force_dot_nps = p.max_abs_operator_force_rate_nps;
  c.force_ddot_nps2 = -p.max_abs_operator_force_accel_nps2;
  EXPECT_EQ(v.check(c, 0, 0), RejectReason::kNone);
}

// The optional stamp check bounds |age|: future stamps beyond the allowed
// skew are refused too, and extreme stamps do not overflow (UBSan checks).
TEST(CommandValidator, BoundsTheStampAgeBothWays) {
  SafetyParams p;
  p.max_command_age_s = 0.5;
  p.max_clock_skew_s = 0.01;
  CommandValidator v(p);
  const std::int64_t now = 10'000 * kMs;
  ForceCommand c;
  c.stream_id = 7;
  std::uint64_t seq = 0;
  auto check = [&](std::int64_t stamp) {
    c.seq = ++seq;
    c.stamp_ns = stamp;
    return v.check(c, now, now);
  };
  EXPECT_EQ(check(now + 20 * kMs), RejectReason::kStaleStamp);
  EXPECT_EQ(check(now + 5 * kMs), RejectReason::kNone);
  EXPECT_EQ(check(std::numeric_limits<std::int64_t>::min()), RejectReason::kStaleStamp);
  EXPECT_EQ(check(std::numeric_limits<std::int64_t>::max()), RejectReason::kStaleStamp);
  EXPECT_EQ(check(now - 400 * kMs), RejectReason::kNone);
}

// The passivity layer's fields (docs/passivity.md, "Energy on the wire"):
// non-finite energy or wave is non_finite, a negative cumulative energy
// out_of_range; a refused sample does not advance the stream.
TEST(CommandValidator, RefusesBadPassivityFields) {
  SafetyParams p;
  CommandValidator v(p);
  ForceCommand c;
  c.stream_id = 7;
  c.force_n = 0.0005;
  std::uint64_t seq = 0;
  auto check = [&](double energy_j, double wave) {
    c.seq = ++seq;
    c.energy_in_j = energy_j;
    c.wave_sqrt_w = wave;
    return v.check(c, 0, 0);
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check(std::nan(""), 0.0), RejectReason::kNonFinite);
  EXPECT_EQ(check(kInf, 0.0), RejectReason::kNonFinite);
  EXPECT_EQ(check(0.0, std::nan("")), RejectReason::kNonFinite);
  EXPECT_EQ(check(0.0, -kInf), RejectReason::kNonFinite);
  EXPECT_EQ(check(-1e-9, 0.0), RejectReason::kOutOfRange);
  EXPECT_EQ(check(-kInf, 0.0), RejectReason::kNonFinite);
  EXPECT_EQ(v.last_accepted_seq(), 0u);
  EXPECT_EQ(check(0.0, -0.3), RejectReason::kNone);  // a wave may be negative
  EXPECT_EQ(check(2.5, 0.3), RejectReason::kNone);
  EXPECT_EQ(v.last_accepted_seq(), seq);
  EXPECT_EQ(v.rejected(RejectReason::kNonFinite), 5u);
  EXPECT_EQ(v.rejected(RejectReason::kOutOfRange), 1u);
}

TEST(StateValidator, RefusesBadPassivityFields) {
  StateValidator v(0.02);
  SlaveState s;
  s.stream_id = 1;
  std::int64_t now = 0;
  auto check = [&](double energy_j, double wave) {
    ++s.seq;
    s.energy_in_j = energy_j;
    s.wave_sqrt_w = wave;
    return v.check(s, now += kMs);
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check(std::nan(""), 0.0), RejectReason::kNonFinite);
  EXPECT_EQ(check(0.0, kInf), RejectReason::kNonFinite);
  EXPECT_EQ(check(-0.5, 0.0), RejectReason::kOutOfRange);
  EXPECT_EQ(v.current_stream(), 0u);
  EXPECT_EQ(check(1e-3, -2.0), RejectReason::kNone);
  EXPECT_EQ(v.rejected(RejectReason::kNonFinite), 2u);
  EXPECT_EQ(v.rejected(RejectReason::kOutOfRange), 1u);
}

// The master's side: a restarted slave is a new stream, heard once the old
// one is silent; a replayed or second state stream is refused; a FAULT state
// (finite, as the slave publishes it) reaches the operator.
TEST(StateValidator, FollowsOneSlaveStreamAndAcceptsFault) {
  StateValidator v(0.02);
  SlaveState s;
  s.stream_id = 1;
  std::int64_t now = 0;
  for (s.seq = 1; s.seq <= 100; ++s.seq) ASSERT_EQ(v.check(s, now += kMs), RejectReason::kNone);
  s.seq = 50;
  EXPECT_EQ(v.check(s, now += kMs), RejectReason::kOldOrDuplicateSeq);
  SlaveState other = s;
  other.stream_id = 2;
  other.seq = 1;
  EXPECT_EQ(v.check(other, now += kMs), RejectReason::kOtherStream);
  s.seq = 101;
  s.velocity_mps = std::nan("");
  EXPECT_EQ(v.check(s, now += kMs), RejectReason::kNonFinite);
  s.velocity_mps = 0.0;
  s.status = SlaveStatus::kFault;
  EXPECT_EQ(v.check(s, now += kMs), RejectReason::kNone);
  s.seq = std::uint64_t{1} << 63;
  EXPECT_EQ(v.check(s, now += kMs), RejectReason::kSeqOutOfRange);
  // The slave restarts: its old stream is silent, the new one is heard.
  now += 100 * kMs;
  EXPECT_EQ(v.check(other, now), RejectReason::kNone);
  EXPECT_EQ(v.current_stream(), 2u);
  s.seq = 50;  // the old stream, replayed
  EXPECT_EQ(v.check(s, now += 100 * kMs), RejectReason::kOldOrDuplicateSeq);
}

}  // namespace
}  // namespace ffteleop
