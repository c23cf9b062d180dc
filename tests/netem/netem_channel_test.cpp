#include "netem/engine/netem_channel.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "netem/engine/spec_parser.hpp"

namespace ffteleop::netem {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct TestSample {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
};

NetemChannel<TestSample> channel(const std::string& spec) {
  return NetemChannel<TestSample>(ImpairmentEngine(parse_spec(spec)), sizeof(TestSample));
}

TEST(NetemChannel, ConstantDelayDeliversEverySampleExactlyThatLater) {
  auto link = channel("delay 100ms");
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const std::int64_t now = static_cast<std::int64_t>(k) * kMs;
    link.send(now, TestSample{k, now});
    const auto received = link.receive(now);
    if (k < 100) {
      ASSERT_FALSE(received) << k;
    } else {
      ASSERT_TRUE(received) << k;
      ASSERT_EQ(received->seq, k - 100);
      ASSERT_EQ(now - received->stamp_ns, 100 * kMs);
    }
  }
  EXPECT_EQ(link.counters().delivered, 1900u);
  EXPECT_EQ(link.counters().superseded + link.counters().stale, 0u);
  EXPECT_EQ(link.in_flight(), 100u);
}

TEST(NetemChannel, NeverReturnsADroppedSample) {
  const std::string spec = "delay 100ms loss 10% seed 5";
  // The same engine and seed, outside the channel, say which samples are dropped.
  ImpairmentEngine oracle(parse_spec(spec));
  std::set<std::uint64_t> dropped;
  for (std::uint64_t k = 0; k < 5000; ++k) {
    if (oracle.decide(static_cast<std::int64_t>(k) * kMs, sizeof(TestSample)).drop) {
      dropped.insert(k);
    }
  }
  ASSERT_GT(dropped.size(), 400u);

  auto link = channel(spec);
  std::uint64_t received_count = 0;
  for (std::uint64_t k = 0; k < 5200; ++k) {
    const std::int64_t now = static_cast<std::int64_t>(k) * kMs;
    if (k < 5000) link.send(now, TestSample{k, now});
    if (const auto received = link.receive(now)) {
      ASSERT_EQ(dropped.count(received->seq), 0u) << received->seq;
      ASSERT_EQ(now - received->stamp_ns, 100 * kMs);
      ++received_count;
    }
  }
  EXPECT_EQ(received_count, 5000u - dropped.size());
  EXPECT_EQ(link.engine().counters().dropped, dropped.size());
}

// The channel holds no more copies than the limit, whatever the delay.
TEST(NetemChannel, HoldsAtMostItsLimitAndCountsTheRest) {
  auto held = channel("delay 1000000s");
  for (std::uint64_t k = 0; k < 5000; ++k) {
    const std::int64_t now = static_cast<std::int64_t>(k) * kMs;
    held.send(now, TestSample{k, now});
    ASSERT_FALSE(held.receive(now));
  }
  EXPECT_EQ(held.in_flight(), 1000u);
  EXPECT_EQ(held.engine().counters().over_limit, 4000u);
  EXPECT_EQ(held.engine().counters().dropped, 0u);

  // 100 ms at 1 kHz needs 100 places: with 50, samples are lost to the limit.
  auto small = channel("delay 100ms limit 50");
  std::uint64_t received = 0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const std::int64_t now = static_cast<std::int64_t>(k) * kMs;
    small.send(now, TestSample{k, now});
    if (small.receive(now)) ++received;
    ASSERT_LE(small.in_flight(), 50u);
  }
  EXPECT_GT(small.engine().counters().over_limit, 900u);
  EXPECT_EQ(received + small.engine().counters().over_limit + small.in_flight(), 2000u);
}

TEST(NetemChannel, ActsOnTheNewestSampleLikeAKeepLastOneReader) {
  // Jitter reorders and duplicates repeat: receive() must never go back in seq.
  auto link = channel("delay 50ms 40ms duplicate 20%");
  std::uint64_t last = 0;
  bool any = false;
  for (std::uint64_t k = 0; k < 20'000; ++k) {
    const std::int64_t now = static_cast<std::int64_t>(k) * kMs;
    link.send(now, TestSample{k, now});
    if (const auto received = link.receive(now)) {
      if (any) {
        ASSERT_GT(received->seq, last);
      }
      last = received->seq;
      any = true;
    }
  }
  const NetemChannelCounters& c = link.counters();
  EXPECT_EQ(c.sent, 20'000u);
  EXPECT_EQ(c.forwarded, c.delivered + c.superseded + c.stale);
  EXPECT_EQ(c.forwarded + link.in_flight(), c.sent + link.engine().counters().duplicated);
  EXPECT_GT(c.stale, 1000u);  // overtaken samples and second copies
  EXPECT_GT(link.engine().counters().reordered, 1000u);
}

TEST(NetemChannel, ReturnsTheNewestOfThoseReleasedTogether) {
  auto link = channel("rate 1kbit");  // 125-byte samples would take 1 s; these are 16 bytes
  for (std::uint64_t k = 0; k < 10; ++k) link.send(0, TestSample{k, 0});
  const auto received = link.receive(10'000'000'000);
  ASSERT_TRUE(received);
  EXPECT_EQ(received->seq, 9u);
  EXPECT_EQ(link.counters().superseded, 9u);
  EXPECT_FALSE(link.receive(20'000'000'000));
}

}  // namespace
}  // namespace ffteleop::netem
