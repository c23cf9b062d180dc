// find_stalls() and the injected-pause filter: what makes a failed live test
// run once more (docs/testing.md).
#include "tests/support/stall_evidence.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ffteleop::testing {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'765'800'000'000'000'000;  // 2025-12-15 12:00:00 UTC

Recording slave_run(int ticks) {
  Recording r;
  r.header.role = "slave";
  r.header.pid = 4242;
  r.header.loop_period_ns = kMs;
  r.header.start_realtime_ns = kT0;
  for (int k = 0; k < ticks; ++k) {
    SlaveStepEntry s;
    s.stamp_ns = kT0 + k * kMs;
    r.slave_steps.push_back(s);
  }
  return r;
}

// Moves every step from `from` on `by_ns` later: a gap before step `from`.
void delay_steps(Recording& r, std::size_t from, std::int64_t by_ns) {
  for (std::size_t k = from; k < r.slave_steps.size(); ++k) r.slave_steps[k].stamp_ns += by_ns;
}

EventEntry overrun(std::int64_t stamp_ns, double ticks) {
  return {stamp_ns, EventKind::kLoopOverrun, ticks, ""};
}

TEST(StallEvidence, ASteadyLoopHasNoStall) {
  Recording r = slave_run(5000);
  r.events.push_back(overrun(kT0 + 100 * kMs, 3));  // short overruns are not stalls
  r.events.push_back({kT0 + 200 * kMs, EventKind::kDeadlineMissed, 50, ""});
  EXPECT_TRUE(find_stalls(r).empty());
}

TEST(StallEvidence, AGapBetweenSlaveStepsLongerThanTheThresholdIsAStall) {
  Recording r = slave_run(1000);
  delay_steps(r, 500, 24 * kMs);  // 25 ms from step 499 to step 500
  const std::vector<Stall> stalls = find_stalls(r);
  ASSERT_EQ(stalls.size(), 1u);
  EXPECT_EQ(stalls[0].start_ns, kT0 + 499 * kMs);
  EXPECT_EQ(stalls[0].end_ns, kT0 + 524 * kMs);
  EXPECT_EQ(stalls[0].length_ns, 25 * kMs);
  EXPECT_EQ(stalls[0].what, "no slave step for 25.0 ms");
}

TEST(StallEvidence, OnlyMoreThanTheThresholdCounts) {
  Recording r = slave_run(1000);
  delay_steps(r, 500, 19 * kMs);                     // exactly 20 ms
  r.events.push_back(overrun(kT0 + 800 * kMs, 20));  // exactly 20 ms
  EXPECT_TRUE(find_stalls(r).empty());
  EXPECT_EQ(find_stalls(r, 19 * kMs).size(), 2u);
  EXPECT_TRUE(find_stalls(r, 50 * kMs).empty());
}

TEST(StallEvidence, ALoopOverrunCountsItsMissedTicksInTheHeadersPeriod) {
  Recording r = slave_run(10);
  r.events.push_back(overrun(kT0 + 100 * kMs, 21));
  std::vector<Stall> stalls = find_stalls(r);
  ASSERT_EQ(stalls.size(), 1u);
  EXPECT_EQ(stalls[0].length_ns, 21 * kMs);
  EXPECT_EQ(stalls[0].end_ns, kT0 + 100 * kMs);
  EXPECT_EQ(stalls[0].start_ns, kT0 + 79 * kMs);
  EXPECT_EQ(stalls[0].what, "LOOP_OVERRUN 21 ticks");

  r.header.loop_period_ns = 2 * kMs;  // 12 ticks of 2 ms: 24 ms
  r.events = {overrun(kT0 + 100 * kMs, 12)};
  stalls = find_stalls(r);
  ASSERT_EQ(stalls.size(), 1u);
  EXPECT_EQ(stalls[0].length_ns, 24 * kMs);

  r.header.loop_period_ns = 0;  // unknown: 1 ms
  EXPECT_TRUE(find_stalls(r).empty());
}

TEST(StallEvidence, AnOverrunAndTheGapItLeavesAreOneStall) {
  Recording r = slave_run(1000);
  delay_steps(r, 500, 29 * kMs);                     // 30 ms without a step
  r.events.push_back(overrun(kT0 + 529 * kMs, 29));  // logged when the loop ran again
  delay_steps(r, 800, 40 * kMs);                     // a second stall, gap only
  const std::vector<Stall> stalls = find_stalls(r);
  ASSERT_EQ(stalls.size(), 2u);
  EXPECT_EQ(stalls[0].length_ns, 30 * kMs);
  EXPECT_EQ(stalls[0].what, "no slave step for 30.0 ms; LOOP_OVERRUN 29 ticks");
  EXPECT_EQ(stalls[1].length_ns, 41 * kMs);
  EXPECT_LT(stalls[0].end_ns, stalls[1].start_ns);
}

TEST(StallEvidence, TheMastersLoopIsItsCommandsSent) {
  Recording r;
  r.header.role = "master";
  for (int k = 0; k < 100; ++k) {
    SentCommandEntry c;
    c.command.seq = k + 1;
    c.send_stamp_ns = kT0 + k * kMs + (k >= 50 ? 60 * kMs : 0);
    r.commands_sent.push_back(c);
  }
  // Received samples are not a loop: a link silent for long is no stall.
  ReceivedStateEntry s;
  s.reception_stamp_ns = kT0;
  r.states_received.push_back(s);
  s.reception_stamp_ns = kT0 + 900 * kMs;
  r.states_received.push_back(s);
  const std::vector<Stall> stalls = find_stalls(r);
  ASSERT_EQ(stalls.size(), 1u);
  EXPECT_EQ(stalls[0].length_ns, 61 * kMs);
  EXPECT_EQ(stalls[0].what, "no command sent for 61.0 ms");
}

TEST(StallEvidence, StallsOverlappingAPauseTheTestCausedAreNotEvidence) {
  Recording r = slave_run(3000);
  delay_steps(r, 1000, 499 * kMs);  // SIGSTOP for 0.5 s
  delay_steps(r, 2000, 30 * kMs);   // and a stall of the machine's
  const std::vector<Stall> stalls = find_stalls(r);
  ASSERT_EQ(stalls.size(), 2u);
  const std::vector<InjectedPause> pauses = {
      {"slave.rec", kT0 + 1000 * kMs, kT0 + 1490 * kMs, "SIGSTOP"}};
  std::vector<Stall> injected;
  const std::vector<Stall> evidence = drop_injected(stalls, "slave.rec", pauses, &injected);
  ASSERT_EQ(evidence.size(), 1u);
  EXPECT_EQ(evidence[0].length_ns, 31 * kMs);
  ASSERT_EQ(injected.size(), 1u);
  EXPECT_EQ(injected[0].length_ns, 500 * kMs);
  // A pause of another process is no excuse for this one's stall.
  EXPECT_EQ(drop_injected(stalls, "slave2.rec", pauses).size(), 2u);
}

TEST(StallEvidence, InjectedPausesReadBackAsWritten) {
  const InjectedPause p{"master.rec", 10, 20, "SIGSTOP master 0.5 s, seed 31"};
  const std::vector<InjectedPause> back =
      parse_injected_pauses("# comment\n\n" + format_injected_pause(p) + "\nslave.rec 1 2\n");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].recording, "master.rec");
  EXPECT_EQ(back[0].from_ns, 10);
  EXPECT_EQ(back[0].to_ns, 20);
  EXPECT_EQ(back[0].what, p.what);
  EXPECT_EQ(back[1].what, "");
  EXPECT_THROW(parse_injected_pauses("master.rec 10\n"), std::invalid_argument);
  EXPECT_THROW(parse_injected_pauses("master.rec 20 10 backwards\n"), std::invalid_argument);
  EXPECT_THROW(parse_injected_pauses("master.rec ten 20\n"), std::invalid_argument);
}

TEST(StallEvidence, AStallLineNamesFileProcessWallTimeAndLength) {
  Recording r = slave_run(1000);
  delay_steps(r, 500, 24 * kMs);
  const std::vector<Stall> stalls = find_stalls(r);
  ASSERT_EQ(stalls.size(), 1u);
  EXPECT_EQ(format_stall("dir/slave.rec", r.header, stalls[0]),
            "dir/slave.rec: slave pid 4242: 2025-12-15 12:00:00.499 UTC (+0.499 s into the "
            "recording): stall of 25.0 ms (no slave step for 25.0 ms)");
  RecordingHeader unknown;
  EXPECT_EQ(process_name(unknown), "unknown pid 0");
  EXPECT_EQ(format_wall_time(0), "1970-01-01 00:00:00.000 UTC");
}

}  // namespace
}  // namespace ffteleop::testing
