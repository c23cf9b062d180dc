// The live relay's per-direction logic (netem/relay/relay_link.hpp) and its
// statistics, in virtual time.
#include "netem/relay/relay_link.hpp"

#include <gtest/gtest.h>

#include <string>

#include "netem/engine/schedule.hpp"
#include "netem/engine/spec_parser.hpp"
#include "netem/relay/relay_stats.hpp"

namespace ffteleop::netem {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct TestSample {
  std::uint64_t seq = 0;
};

// A delay far beyond the run keeps every sample: the limit bounds the queue.
TEST(RelayLink, HoldsAtMostTheLimitAndCountsTheRestApart) {
  RelayLink<TestSample> link(ImpairmentEngine(parse_spec("delay 1000000s limit 10")), 48);
  for (std::uint64_t k = 0; k < 100; ++k) link.arrive(static_cast<std::int64_t>(k) * kMs, {k});
  EXPECT_EQ(link.in_flight(), 10u);
  const RelayLinkStats& stats = link.stats();
  EXPECT_EQ(stats.engine.samples, 100u);
  EXPECT_EQ(stats.engine.over_limit, 90u);
  EXPECT_EQ(stats.engine.dropped, 0u);
  EXPECT_EQ(stats.max_in_flight, 10u);
  EXPECT_NE(stats_line("forward", stats, link.in_flight()).find("0 dropped, 90 over limit"),
            std::string::npos)
      << stats_line("forward", stats, link.in_flight());
  EXPECT_NE(stats_json(stats, link.in_flight()).find("\"over_limit\": 90"), std::string::npos)
      << stats_json(stats, link.in_flight());
}

TEST(RelayLink, AReplacedEngineKeepsItsOverLimitCount) {
  RelayLink<TestSample> link(ImpairmentEngine(parse_spec("delay 1000000s limit 5")), 48);
  for (std::uint64_t k = 0; k < 8; ++k) link.arrive(static_cast<std::int64_t>(k) * kMs, {k});
  // A schedule of two steps replaces the engine; the queue keeps its copies.
  link.change(parse_impairment("0s delay 1000000s limit 6; 1000s delay 1ms"));
  for (std::uint64_t k = 8; k < 12; ++k) link.arrive(static_cast<std::int64_t>(k) * kMs, {k});
  EXPECT_EQ(link.in_flight(), 6u);
  EXPECT_EQ(link.stats().engine.over_limit, 3u + 3u);
  EXPECT_EQ(link.stats().engine.samples, 12u);
}

TEST(RelayLink, NoDelayReleasesAtOnceAndTheLimitNeverBites) {
  RelayLink<TestSample> link(ImpairmentEngine(parse_spec("limit 1")), 48);
  std::uint64_t written = 0;
  for (std::uint64_t k = 0; k < 100; ++k) {
    const std::int64_t now = static_cast<std::int64_t>(k) * kMs;
    link.arrive(now, {k});
    written += link.release_due(now, [](const TestSample&) { return true; });
  }
  EXPECT_EQ(written, 100u);
  EXPECT_EQ(link.stats().engine.over_limit, 0u);
}

}  // namespace
}  // namespace ffteleop::netem
