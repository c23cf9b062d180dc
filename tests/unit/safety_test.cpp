#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/safety/safety_supervisor.hpp"
#include "common/safety/sample_validator.hpp"

namespace ffteleop {
namespace {

constexpr std::int64_t kMs = 1'000'000;

class Supervisor : public ::testing::Test {
 protected:
  SupervisorOutput tick(bool accepted, bool alive = true) {
    now_ += kMs;
    return supervisor_.update({now_, accepted, deadline_total_, alive});
  }
  SupervisorOutput activate() {
    SupervisorOutput out;
    for (int i = 0; i < params_.fresh_commands_to_resume; ++i) out = tick(true);
    return out;
  }
  SafetyParams params_;
  SafetySupervisor supervisor_{params_};
  std::int64_t now_ = 0;
  std::uint64_t deadline_total_ = 0;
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
  EXPECT_EQ(out.hold_factor, 1.0);  // nothing applied yet: no ramp needed
}

TEST_F(Supervisor, TimeoutEntersSafeHoldAndRampsTheCommandDownWithoutAStep) {
  activate();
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

// Whatever made it hold (here DDS deadline misses, which come before the
// watchdog), a held slave forgets the old stream's seq once a period passes
// without an accepted command, so a restarted master starting at seq 1 is
// heard; while commands are accepted, seq order is kept.
TEST_F(Supervisor, ForgetsTheSequenceWhileHeldAndSilentOnly) {
  EXPECT_FALSE(activate().forget_sequence);
  EXPECT_FALSE(tick(false).forget_sequence);  // ACTIVE: one silent period is not a hold
  deadline_total_ += 2;
  const SupervisorOutput held = tick(false);
  EXPECT_EQ(held.status, SlaveStatus::kSafeHold);
  EXPECT_EQ(held.cause, HoldCause::kDeadline);
  EXPECT_TRUE(held.forget_sequence);
  EXPECT_FALSE(tick(true).forget_sequence);  // held but hearing a stream: keep its order
  EXPECT_TRUE(tick(false).forget_sequence);
}

TEST_F(Supervisor, ARestartedMasterIsHeardAfterADeadlineHold) {
  CommandValidator validator(params_);
  ForceCommand c;
  auto period = [&](bool send) {
    bool accepted = false;
    if (send) accepted = validator.check(c, now_ + kMs) == RejectReason::kNone;
    const SupervisorOutput out = tick(accepted);
    if (out.forget_sequence) validator.restart_sequence();
    return out;
  };
  for (c.seq = 1; c.seq <= 1500; ++c.seq) period(true);  // the first master
  deadline_total_ += 2;                                  // killed: two deadlines missed
  EXPECT_EQ(period(false).status, SlaveStatus::kSafeHold);
  SupervisorOutput out;
  for (c.seq = 1; c.seq <= static_cast<std::uint64_t>(params_.fresh_commands_to_resume); ++c.seq) {
    out = period(true);  // the new master, from seq 1
  }
  EXPECT_EQ(out.status, SlaveStatus::kActive);
  EXPECT_EQ(validator.rejected(RejectReason::kOldOrDuplicateSeq), 0u);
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
    c.seq = seq;
    c.stamp_ns = stamp;
    c.force_n = force;
    return c;
  };
  EXPECT_EQ(v.check(command(1, 0.001), now), RejectReason::kNone);
  EXPECT_EQ(v.check(command(2, std::nan("")), now), RejectReason::kNonFinite);
  EXPECT_EQ(v.check(command(3, std::numeric_limits<double>::infinity()), now),
            RejectReason::kNonFinite);
  EXPECT_EQ(v.check(command(4, 1e9), now), RejectReason::kOutOfRange);
  EXPECT_EQ(v.check(command(1, 0.001), now), RejectReason::kOldOrDuplicateSeq);
  EXPECT_EQ(v.check(command(0, 0.001), now), RejectReason::kOldOrDuplicateSeq);
  EXPECT_EQ(v.check(command(5, 0.001, now - 600 * kMs), now), RejectReason::kStaleStamp);
  EXPECT_EQ(v.check(command(static_cast<std::uint64_t>(-5), 0.001), now),
            RejectReason::kSeqOutOfRange);
  EXPECT_EQ(v.check(command(1 + kMaxSeqJump + 1, 0.001), now), RejectReason::kSeqOutOfRange);
  EXPECT_EQ(v.check(command(6, -0.002), now), RejectReason::kNone);
  EXPECT_EQ(v.check(command(6 + kMaxSeqJump, 0.001), now), RejectReason::kNone);
  EXPECT_EQ(v.last_accepted_seq(), 6u + kMaxSeqJump);
  EXPECT_EQ(v.rejected(RejectReason::kNone), 3u);
  EXPECT_EQ(v.rejected(RejectReason::kSeqOutOfRange), 2u);
  EXPECT_EQ(v.rejected(RejectReason::kNonFinite), 2u);
  EXPECT_EQ(v.rejected(RejectReason::kOutOfRange), 1u);
  EXPECT_EQ(v.rejected(RejectReason::kOldOrDuplicateSeq), 2u);
  EXPECT_EQ(v.rejected(RejectReason::kStaleStamp), 1u);
}

TEST(CommandValidator, AcceptsARestartedStreamOnlyAfterRestartSequence) {
  CommandValidator v{SafetyParams{}};
  ForceCommand c;
  c.seq = 500;
  EXPECT_EQ(v.check(c, 0), RejectReason::kNone);
  c.seq = 1;
  EXPECT_EQ(v.check(c, 0), RejectReason::kOldOrDuplicateSeq);
  v.restart_sequence();
  EXPECT_EQ(v.check(c, 0), RejectReason::kNone);
  EXPECT_EQ(v.check(c, 0), RejectReason::kOldOrDuplicateSeq);
}

TEST(StateValidator, RejectsNonFiniteAndOldStates) {
  StateValidator v;
  SlaveState s;
  s.seq = 5;
  EXPECT_EQ(v.check(s), RejectReason::kNone);
  EXPECT_EQ(v.check(s), RejectReason::kOldOrDuplicateSeq);
  s.seq = 6;
  s.velocity_mps = std::nan("");
  EXPECT_EQ(v.check(s), RejectReason::kNonFinite);
  s.velocity_mps = 0;
  s.seq = std::uint64_t{1} << 63;
  EXPECT_EQ(v.check(s), RejectReason::kSeqOutOfRange);
  s.seq = 1;
  EXPECT_EQ(v.check(s), RejectReason::kOldOrDuplicateSeq);
  v.restart_sequence();
  EXPECT_EQ(v.check(s), RejectReason::kNone);
}

}  // namespace
}  // namespace ffteleop
