#include "netem/engine/impairment_engine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "netem/engine/spec_parser.hpp"

namespace ffteleop::netem {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSecond = 1'000'000'000;

std::vector<Decision> run(const std::string& spec, int samples, std::int64_t period_ns = kMs,
                          std::size_t size = 100) {
  ImpairmentEngine engine(parse_spec(spec));
  std::vector<Decision> out;
  out.reserve(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) out.push_back(engine.decide(i * period_ns, size));
  return out;
}

bool same(const Decision& a, const Decision& b) {
  return a.drop == b.drop && a.copies == b.copies && a.release_ns == b.release_ns &&
         a.reordered == b.reordered;
}

TEST(ImpairmentEngine, NoSpecDeliversEverySampleAtOnce) {
  ImpairmentEngine engine;
  for (int i = 0; i < 100; ++i) {
    const Decision d = engine.decide(i * kMs, 100);
    ASSERT_FALSE(d.drop);
    ASSERT_EQ(d.copies, 1);
    ASSERT_EQ(d.release_ns[0], i * kMs);
    ASSERT_FALSE(d.reordered);
  }
}

TEST(ImpairmentEngine, ConstantDelay) {
  const auto decisions = run("delay 100ms", 1000);
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    ASSERT_EQ(decisions[i].release_ns[0], static_cast<std::int64_t>(i) * kMs + 100 * kMs);
  }
}

TEST(ImpairmentEngine, DuplicateRateMatchesItsPercentage) {
  const auto decisions = run("duplicate 10%", 100'000);
  const auto twice = std::count_if(decisions.begin(), decisions.end(),
                                   [](const Decision& d) { return d.copies == 2; });
  EXPECT_NEAR(static_cast<double>(twice) / 1e5, 0.10, 0.004);
  for (const Decision& d : decisions) {
    ASSERT_FALSE(d.drop);
    if (d.copies == 2) {
      ASSERT_EQ(d.release_ns[0], d.release_ns[1]);
    }
  }
}

TEST(ImpairmentEngine, DuplicateAndLossFollowTheKernelArithmetic) {
  // The loss takes one of the two copies away, so every sample still arrives once.
  const auto decisions = run("duplicate 100% loss 100%", 1000);
  for (const Decision& d : decisions) {
    ASSERT_FALSE(d.drop);
    ASSERT_EQ(d.copies, 1);
  }
  // The surviving duplicate meets the loss model again: P(2 copies) = (1 - L)^2.
  const auto lossy = run("duplicate 100% loss 20%", 100'000);
  const auto twice =
      std::count_if(lossy.begin(), lossy.end(), [](const Decision& d) { return d.copies == 2; });
  EXPECT_NEAR(static_cast<double>(twice) / 1e5, 0.64, 0.006);
}

TEST(ImpairmentEngine, ReorderSendsItsPercentageAtOnce) {
  const auto decisions = run("delay 10ms reorder 25%", 100'000);
  int at_once = 0;
  int reordered = 0;
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    const std::int64_t now = static_cast<std::int64_t>(i) * kMs;
    const std::int64_t delay = decisions[i].release_ns[0] - now;
    ASSERT_TRUE(delay == 0 || delay == 10 * kMs);
    at_once += delay == 0 ? 1 : 0;
    reordered += decisions[i].reordered ? 1 : 0;
    // Only a sample sent at once can overtake those still waiting their 10 ms.
    if (decisions[i].reordered) {
      ASSERT_EQ(delay, 0);
    }
  }
  EXPECT_NEAR(at_once / 1e5, 0.25, 0.005);
  EXPECT_NEAR(reordered / 1e5, 0.25, 0.005);
}

TEST(ImpairmentEngine, ReorderGapSendsEveryNthAtOnce) {
  // tc-netem(8): "gap 5 delay 10ms" with reorder 100 %: the 5th, 10th, ... go at once.
  const auto decisions = run("delay 10ms reorder 100% gap 5", 100);
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    const bool at_once = decisions[i].release_ns[0] == static_cast<std::int64_t>(i) * kMs;
    ASSERT_EQ(at_once, i % 5 == 4) << i;
  }
  // With P < 100 %: after N - 1 delayed samples, each further one goes with P,
  // so 1 in N - 1 + 1/P: 1/6 for gap 3 and 25 %.
  const auto gapped = run("delay 10ms reorder 25% gap 3", 100'000);
  int at_once = 0;
  for (std::size_t i = 0; i < gapped.size(); ++i) {
    at_once += gapped[i].release_ns[0] == static_cast<std::int64_t>(i) * kMs ? 1 : 0;
  }
  EXPECT_NEAR(at_once / 1e5, 1.0 / 6.0, 0.005);
}

TEST(ImpairmentEngine, NetemPolicyLetsJitterReorder) {
  const auto decisions = run("delay 100ms 50ms", 10'000);
  const auto reordered = std::count_if(decisions.begin(), decisions.end(),
                                       [](const Decision& d) { return d.reordered; });
  EXPECT_GT(reordered, 5'000);  // 1 ms apart, +-50 ms of jitter: most overtake someone
}

TEST(ImpairmentEngine, FifoPolicyNeverReorders) {
  const auto decisions = run("delay 100ms 50ms distribution normal reorder-policy fifo", 10'000);
  std::int64_t last = 0;
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    const Decision& d = decisions[i];
    ASSERT_FALSE(d.reordered);
    ASSERT_GE(d.release_ns[0], last);
    ASSERT_GE(d.release_ns[0], static_cast<std::int64_t>(i) * kMs);
    last = d.release_ns[0];
  }
}

TEST(ImpairmentEngine, NegativeDelaysAreClampedToNow) {
  const auto decisions = run("delay 1ms 10ms", 10'000);
  int at_now = 0;
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    const std::int64_t delay = decisions[i].release_ns[0] - static_cast<std::int64_t>(i) * kMs;
    ASSERT_GE(delay, 0);
    ASSERT_LT(delay, 11 * kMs);
    at_now += delay == 0 ? 1 : 0;
  }
  EXPECT_NEAR(at_now / 1e4, 0.45, 0.02);  // P(1 ms + U(-10, 10) ms < 0)
}

TEST(ImpairmentEngine, RateSerializesSamples) {
  // 1 kbit/s, 125 bytes = 1000 bits: sent together, they leave 1 s apart.
  const auto decisions = run("rate 1kbit", 5, 0, 125);
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    EXPECT_EQ(decisions[i].release_ns[0], static_cast<std::int64_t>(i + 1) * kSecond);
  }
  // The delay comes after the link; an idle link starts at the arrival.
  ImpairmentEngine engine(parse_spec("delay 100ms rate 1kbit"));
  EXPECT_EQ(engine.decide(0, 125).release_ns[0], kSecond + 100 * kMs);
  EXPECT_EQ(engine.decide(0, 125).release_ns[0], 2 * kSecond + 100 * kMs);
  EXPECT_EQ(engine.decide(5 * kSecond, 125).release_ns[0], 6 * kSecond + 100 * kMs);
}

TEST(ImpairmentEngine, RateCountsOverheadAndCells) {
  // 125 + 25 = 150 bytes, in 50-byte cells of 50 + 10 bytes: 180 bytes = 1.44 s at 1 kbit/s.
  ImpairmentEngine engine(parse_spec("rate 1kbit 25 50 10"));
  EXPECT_EQ(engine.decide(0, 125).release_ns[0], 1'440 * kMs);
  // tc's kbps is kilobytes per second: 1000 bytes take 1 s.
  ImpairmentEngine bytes(parse_spec("rate 1kbps"));
  EXPECT_EQ(bytes.decide(0, 1000).release_ns[0], kSecond);
}

// Serializing 2^30 bytes at 1 bit/s takes 8.6e18 ns: the second sample's
// release overflowed int64. Release instants saturate at 2^62 ns instead.
TEST(ImpairmentEngine, HugeSerializationTimesSaturateInsteadOfOverflowing) {
  constexpr std::int64_t kLatest = std::int64_t{1} << 62;
  for (const char* text : {"rate 1bit 2147483647", "delay 1000000s rate 1bit 2147483647",
                           "rate 1bit 2147483647 slot 1000000s 1000000s",
                           "rate 1bit 2147483647 reorder-policy fifo"}) {
    ImpairmentEngine engine(parse_spec(text));
    std::int64_t last = 0;
    for (int i = 0; i < 5; ++i) {
      const Decision d = engine.decide(i * kMs, 100);
      ASSERT_EQ(d.copies, 1) << text;
      EXPECT_GE(d.release_ns[0], last) << text << ", sample " << i;
      EXPECT_LE(d.release_ns[0], kLatest) << text << ", sample " << i;
      last = d.release_ns[0];
    }
    EXPECT_EQ(last, kLatest) << text;
  }
}

TEST(ImpairmentEngine, LimitDropsACopyWhenTheQueueHoldsThatMany) {
  ImpairmentEngine engine(parse_spec("delay 10s limit 3"));
  EXPECT_EQ(engine.decide(0, 100, 2).copies, 1);
  const Decision full = engine.decide(kMs, 100, 3);
  EXPECT_TRUE(full.drop);
  EXPECT_EQ(full.copies, 0);
  EXPECT_EQ(full.over_limit, 1);
  EXPECT_EQ(engine.decide(2 * kMs, 100, 2).copies, 1);  // room again
  EXPECT_EQ(engine.counters().over_limit, 1u);
  EXPECT_EQ(engine.counters().dropped, 0u);  // counted apart from losses
  EXPECT_EQ(engine.counters().copies, 2u);
}

TEST(ImpairmentEngine, TheDefaultLimitIsTcs1000Packets) {
  ImpairmentEngine engine(parse_spec("delay 100ms"));
  EXPECT_EQ(engine.decide(0, 100, 999).copies, 1);
  EXPECT_TRUE(engine.decide(0, 100, 1000).drop);
  ImpairmentEngine none;  // no spec: the same limit
  EXPECT_TRUE(none.decide(0, 100, 1000).drop);
}

TEST(ImpairmentEngine, ADuplicateMeetsTheLimitOnceMore) {
  ImpairmentEngine engine(parse_spec("delay 1s duplicate 100% limit 2"));
  EXPECT_EQ(engine.decide(0, 100, 0).copies, 2);
  const Decision one = engine.decide(kMs, 100, 1);
  EXPECT_FALSE(one.drop);
  EXPECT_EQ(one.copies, 1);
  EXPECT_EQ(one.over_limit, 1);
  const Decision none = engine.decide(2 * kMs, 100, 2);
  EXPECT_TRUE(none.drop);
  EXPECT_EQ(none.over_limit, 2);
  EXPECT_EQ(engine.counters().over_limit, 3u);
  EXPECT_EQ(engine.counters().duplicated, 1u);
}

TEST(ImpairmentEngine, ACopyOverTheLimitLeavesTheRateQueueAlone) {
  // 125 bytes take 1 s at 1 kbit/s; the refused copy takes no turn on the link.
  ImpairmentEngine engine(parse_spec("rate 1kbit limit 1"));
  EXPECT_EQ(engine.decide(0, 125, 0).release_ns[0], kSecond);
  EXPECT_TRUE(engine.decide(0, 125, 1).drop);
  EXPECT_EQ(engine.decide(0, 125, 0).release_ns[0], 2 * kSecond);
}

TEST(ImpairmentEngine, SlotsReleaseInBursts) {
  // A slot opens 10 ms after the first sample ready after the last slot time.
  const auto decisions = run("slot 10ms 10ms", 25);
  for (std::size_t i = 0; i < decisions.size(); ++i) {
    const std::int64_t expected = i <= 10 ? 10 * kMs : i <= 21 ? 21 * kMs : 32 * kMs;
    EXPECT_EQ(decisions[i].release_ns[0], expected) << i;
  }
  // With at most 3 packets a slot, the next slot opens 10 ms after a full one.
  const auto limited = run("slot 10ms 10ms packets 3", 7);
  const std::vector<std::int64_t> expected = {10, 10, 10, 20, 20, 20, 30};
  for (std::size_t i = 0; i < limited.size(); ++i) {
    EXPECT_EQ(limited[i].release_ns[0], expected[i] * kMs) << i;
  }
  // Slot lengths are uniform in [MIN, MAX).
  const auto random = run("slot 5ms 15ms packets 1", 1000);
  for (std::size_t i = 1; i < random.size(); ++i) {
    const std::int64_t gap = random[i].release_ns[0] - random[i - 1].release_ns[0];
    ASSERT_GE(gap, 5 * kMs);
    ASSERT_LT(gap, 15 * kMs);
  }
}

TEST(ImpairmentEngine, SameSeedSameDecisionsDifferentSeedDifferent) {
  const std::string spec = "delay 100ms 10ms 25% loss 5% duplicate 5% reorder 10% gap 2";
  const auto a = run(spec + " seed 7", 10'000);
  const auto b = run(spec + " seed 7", 10'000);
  const auto c = run(spec + " seed 8", 10'000);
  const auto d = run(spec, 10'000);  // the default seed, also fixed
  const auto e = run(spec + " seed 1", 10'000);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(same(a[i], b[i])) << i;
    ASSERT_TRUE(same(d[i], e[i])) << i;
    differ += same(a[i], c[i]) ? 0 : 1;
  }
  EXPECT_GT(differ, 9'000);
  EXPECT_EQ(ImpairmentEngine::kDefaultSeed, 1u);
}

TEST(ImpairmentEngine, CountsWhatItDoes) {
  ImpairmentEngine engine(parse_spec("delay 10ms reorder 10% loss 10% duplicate 10%"));
  int dropped = 0;
  int duplicated = 0;
  int reordered = 0;
  for (int i = 0; i < 10'000; ++i) {
    const Decision d = engine.decide(i * kMs, 100);
    dropped += d.drop ? 1 : 0;
    duplicated += d.copies == 2 ? 1 : 0;
    reordered += d.reordered ? 1 : 0;
  }
  const EngineCounters& c = engine.counters();
  EXPECT_EQ(c.samples, 10'000u);
  EXPECT_EQ(c.dropped, static_cast<std::uint64_t>(dropped));
  EXPECT_EQ(c.duplicated, static_cast<std::uint64_t>(duplicated));
  EXPECT_EQ(c.reordered, static_cast<std::uint64_t>(reordered));
  EXPECT_EQ(c.copies, static_cast<std::uint64_t>(10'000 - dropped + duplicated));
}

TEST(ImpairmentEngine, ChangeSwitchesAtOnceAndReseedsLikeTc) {
  ImpairmentEngine engine(parse_spec("delay 10ms"));
  EXPECT_EQ(engine.decide(0, 100).release_ns[0], 10 * kMs);
  engine.change(parse_spec("delay 10ms 5ms seed 3"));
  ImpairmentEngine fresh(parse_spec("delay 10ms 5ms seed 3"));
  for (int i = 1; i < 100; ++i) {
    ASSERT_EQ(engine.decide(i * kMs, 100).release_ns, fresh.decide(i * kMs, 100).release_ns);
  }
  EXPECT_EQ(engine.spec(), parse_spec("delay 10ms 5ms seed 3"));
}

TEST(ImpairmentEngine, RefusesATraceThatWasNotLoaded) {
  EXPECT_THROW(ImpairmentEngine(parse_spec("trace /nonexistent.csv")), std::invalid_argument);
}

}  // namespace
}  // namespace ffteleop::netem
