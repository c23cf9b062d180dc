#include "netem/engine/schedule.hpp"

#include <gtest/gtest.h>

#include <string>

#include "netem/engine/impairment_engine.hpp"
#include "netem/engine/spec_error.hpp"
#include "netem/engine/spec_parser.hpp"

namespace ffteleop::netem {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSecond = 1'000'000'000;

std::string error_of(const std::string& text) {
  try {
    parse_schedule(text);
  } catch (const SpecError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Schedule, ParsesStepsSeparatedBySemicolonsAndNewlines) {
  const Schedule s = parse_schedule("0s delay 100ms; 10s delay 100ms loss 100%; 11s delay 100ms");
  ASSERT_EQ(s.steps.size(), 3u);
  EXPECT_EQ(s.steps[0], (ScheduleStep{0, parse_spec("delay 100ms")}));
  EXPECT_EQ(s.steps[1], (ScheduleStep{10 * kSecond, parse_spec("delay 100ms loss 100%")}));
  EXPECT_EQ(s.steps[2], (ScheduleStep{11 * kSecond, parse_spec("delay 100ms")}));

  const Schedule lines = parse_schedule(
      "# a link that dies for a second\n"
      "0 delay 100ms    # a bare 0 needs no unit\n"
      "\n"
      "10s loss 100% ; 11000ms\n");
  ASSERT_EQ(lines.steps.size(), 3u);
  EXPECT_EQ(lines.steps[1], (ScheduleStep{10 * kSecond, parse_spec("loss 100%")}));
  EXPECT_EQ(lines.steps[2], (ScheduleStep{11 * kSecond, ImpairmentSpec{}}));
}

TEST(Schedule, RoundTripsThroughToString) {
  const Schedule s = parse_schedule("0s delay 100ms; 10s delay 100ms loss 100%; 11.5s");
  EXPECT_EQ(to_string(s), "0us delay 100ms; 10s delay 100ms loss random 100%; 11500ms");
  EXPECT_EQ(parse_schedule(to_string(s)), s);
}

TEST(Schedule, MalformedSchedulesGiveExactMessages) {
  EXPECT_EQ(error_of("10 delay 1ms"),
            "netem schedule: step 1, word 1 '10' (column 1): expected a step time like 10s (units "
            "s, ms, us, ns)");
  EXPECT_EQ(error_of("-1s delay 1ms"),
            "netem schedule: step 1, word 1 '-1s' (column 1): expected a step time, not a "
            "negative one");
  EXPECT_EQ(error_of("0s delay 100ms; 5s loss 1%; 2s delay 1ms"),
            "netem schedule: step 3, word 1 '2s' (column 29): expected a time after 5s: steps must "
            "be in increasing time order");
  EXPECT_EQ(error_of("0s delay 1ms; 1s delya 1ms"),
            "netem schedule: step 2, word 2 'delya' (column 18): expected a keyword (delay, "
            "distribution, loss, duplicate, reorder, gap, rate, slot, seed, trace, "
            "reorder-policy, limit)");
  EXPECT_EQ(error_of("0s delay 1ms\n1s loss"),
            "netem schedule: step 2, word 3 (end of step, line 2, column 8): expected random, "
            "state, gemodel or a percentage after 'loss'");
  EXPECT_EQ(error_of("0s delay; 1s"),
            "netem schedule: step 1, word 3 (end of step, column 9): expected a time like 100ms "
            "(units s, ms, us, ns; a bare number is microseconds) after 'delay'");
}

TEST(Schedule, EngineSwitchesSpecAtTheStepTimes) {
  ImpairmentEngine engine(
      parse_schedule("0s delay 100ms; 10s delay 100ms loss 100%; 11s delay 100ms"));
  for (std::int64_t t = 0; t < 12 * kSecond; t += kMs) {
    const Decision d = engine.decide(t, 100);
    if (t >= 10 * kSecond && t < 11 * kSecond) {
      ASSERT_TRUE(d.drop) << t;
    } else {
      ASSERT_FALSE(d.drop) << t;
      ASSERT_EQ(d.release_ns[0], t + 100 * kMs) << t;
    }
  }
  EXPECT_EQ(engine.counters().dropped, 1000u);
  EXPECT_EQ(engine.spec(), parse_spec("delay 100ms"));
}

TEST(Schedule, NoImpairmentBeforeTheFirstStep) {
  ImpairmentEngine engine(parse_schedule("1s delay 100ms"));
  EXPECT_EQ(engine.decide(999 * kMs, 100).release_ns[0], 999 * kMs);
  EXPECT_EQ(engine.decide(kSecond, 100).release_ns[0], kSecond + 100 * kMs);
}

TEST(Schedule, AStepsSeedRestartsTheRandomStream) {
  ImpairmentEngine scheduled(parse_schedule("0s delay 10ms 5ms; 1s delay 10ms 5ms seed 9"));
  ImpairmentEngine fresh(parse_spec("delay 10ms 5ms seed 9"));
  for (std::int64_t t = 0; t < kSecond; t += kMs) scheduled.decide(t, 100);
  for (std::int64_t t = kSecond; t < 2 * kSecond; t += kMs) {
    ASSERT_EQ(scheduled.decide(t, 100).release_ns, fresh.decide(t, 100).release_ns);
  }
}

TEST(Schedule, ParseImpairmentTakesASpecOrASchedule) {
  EXPECT_EQ(parse_impairment("delay 100ms"),
            (Schedule{{ScheduleStep{0, parse_spec("delay 100ms")}}}));
  EXPECT_EQ(parse_impairment("0s delay 1ms; 2s loss 1%"),
            parse_schedule("0s delay 1ms; 2s loss 1%"));
  EXPECT_EQ(parse_impairment(""), (Schedule{{ScheduleStep{0, ImpairmentSpec{}}}}));
}

}  // namespace
}  // namespace ffteleop::netem
