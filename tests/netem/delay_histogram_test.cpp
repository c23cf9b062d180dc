#include "netem/engine/delay_histogram.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ffteleop::netem {
namespace {

constexpr std::int64_t kUs = 1'000;
constexpr std::int64_t kMs = 1'000'000;

TEST(DelayHistogram, QuantilesAreBinUpperEdges) {
  DelayHistogram h;  // 0.1 ms bins over 0-1000 ms
  EXPECT_EQ(h.bins(), 10'000u);
  for (std::int64_t i = 0; i < 10'000; ++i) h.add(i * 100 * kUs + 50 * kUs);  // one per bin
  EXPECT_EQ(h.count(), 10'000u);
  EXPECT_EQ(*h.quantile_ns(0.5), 500 * kMs);
  EXPECT_EQ(*h.quantile_ns(0.99), 990 * kMs);
  EXPECT_EQ(*h.quantile_ns(1.0), 1000 * kMs);
  EXPECT_EQ(*h.quantile_ns(0.0), 100 * kUs);
  EXPECT_EQ(*h.min_ns(), 50 * kUs);
  EXPECT_EQ(*h.max_ns(), 999'950 * kUs);
  EXPECT_NEAR(*h.mean_ns(), 500 * kMs, 1.0);
}

TEST(DelayHistogram, ConstantDelayIsWithinOneBin) {
  DelayHistogram h;
  for (int i = 0; i < 1000; ++i) h.add(100 * kMs);
  EXPECT_EQ(*h.quantile_ns(0.5), 100 * kMs + 100 * kUs);
  EXPECT_EQ(*h.quantile_ns(0.99), 100 * kMs + 100 * kUs);
  EXPECT_EQ(h.bin_count(1000), 1000u);
}

TEST(DelayHistogram, OutOfRangeDelaysGoToTheirOwnBins) {
  DelayHistogram h(kMs, 10 * kMs);
  h.add(-3 * kMs);
  h.add(5 * kMs);
  h.add(50 * kMs);
  h.add(70 * kMs);
  EXPECT_EQ(h.underflow(), 1u);
  EXPECT_EQ(h.overflow(), 2u);
  EXPECT_EQ(*h.quantile_ns(0.25), -3 * kMs);  // the smallest seen
  EXPECT_EQ(*h.quantile_ns(0.5), 6 * kMs);
  EXPECT_EQ(*h.quantile_ns(0.99), 70 * kMs);  // the largest seen
  h.clear();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_FALSE(h.quantile_ns(0.5));
  EXPECT_FALSE(h.mean_ns());
}

TEST(DelayHistogram, RejectsBadBins) {
  EXPECT_THROW(DelayHistogram(0, 10), std::invalid_argument);
  EXPECT_THROW(DelayHistogram(10, 5), std::invalid_argument);
  EXPECT_THROW(DelayHistogram(1, 1'000'000'000), std::invalid_argument);
}

}  // namespace
}  // namespace ffteleop::netem
