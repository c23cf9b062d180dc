// Loss models through the engine: long-run loss rates and mean burst lengths
// against the Markov-chain theory computed here.
#include "netem/engine/loss_models.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "netem/engine/impairment_engine.hpp"
#include "netem/engine/spec_parser.hpp"

namespace ffteleop::netem {
namespace {

struct LossStats {
  double rate = 0.0;
  double mean_burst = 0.0;  // lost samples per run of consecutive losses
};

LossStats measure(const std::string& spec, int samples) {
  ImpairmentEngine engine(parse_spec(spec));
  int lost = 0;
  int bursts = 0;
  bool previous = false;
  for (int i = 0; i < samples; ++i) {
    const bool drop = engine.decide(i * 1'000'000LL, 100).drop;
    lost += drop ? 1 : 0;
    bursts += (drop && !previous) ? 1 : 0;
    previous = drop;
  }
  return {static_cast<double>(lost) / samples, bursts > 0 ? static_cast<double>(lost) / bursts : 0};
}

template <std::size_t N>
using Matrix = std::array<std::array<double, N>, N>;

// The stationary distribution of a transition matrix, by power iteration.
template <std::size_t N>
std::array<double, N> stationary(const Matrix<N>& p) {
  std::array<double, N> pi{};
  pi.fill(1.0 / N);
  for (int it = 0; it < 100'000; ++it) {
    std::array<double, N> next{};
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t j = 0; j < N; ++j) next[j] += pi[i] * p[i][j];
    }
    pi = next;
  }
  return pi;
}

// 4-state chain: a packet's fate is that of the state it moves into.
// Returns {loss rate, mean burst} = {pi(3)+pi(4), that / rate of good->lost moves}.
LossStats four_state_theory(double p13, double p31, double p32, double p23, double p14) {
  // States 1..4 as indices 0..3; 3 and 4 (indices 2, 3) are losses.
  const Matrix<4> p = {{{1 - p13 - p14, 0, p13, p14},
                        {0, 1 - p23, p23, 0},
                        {p31, p32, 1 - p31 - p32, 0},
                        {1, 0, 0, 0}}};
  const auto pi = stationary(p);
  const double rate = pi[2] + pi[3];
  const double starts = pi[0] * (p[0][2] + p[0][3]) + pi[1] * (p[1][2] + p[1][3]);
  return {rate, rate / starts};
}

// Gilbert-Elliott: the packet arriving in state s is lost with l(s), then the
// state moves. Bursts start with P(not lost at n-1, lost at n).
LossStats gilbert_elliott_theory(double p, double r, double loss_bad, double loss_good) {
  const Matrix<2> m = {{{1 - p, p}, {r, 1 - r}}};
  const std::array<double, 2> loss = {loss_good, loss_bad};
  const auto pi = stationary(m);
  const double rate = pi[0] * loss[0] + pi[1] * loss[1];
  double starts = 0.0;
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t t = 0; t < 2; ++t) starts += pi[s] * (1 - loss[s]) * m[s][t] * loss[t];
  }
  return {rate, rate / starts};
}

TEST(LossModels, RandomLossRateMatchesItsPercentage) {
  const LossStats s = measure("loss random 5%", 100'000);
  EXPECT_NEAR(s.rate, 0.05, 0.003);  // 4 standard errors
  EXPECT_NEAR(s.mean_burst, 1.0 / 0.95, 0.02);
  EXPECT_NEAR(measure("loss 5%", 100'000).rate, s.rate, 1e-12);  // tc's older spelling, same seed
  EXPECT_EQ(measure("loss 0%", 10'000).rate, 0.0);
  EXPECT_EQ(measure("loss 100%", 10'000).rate, 1.0);
}

TEST(LossModels, FourStateReachesItsStationaryRateAndBurstLength) {
  const LossStats theory = four_state_theory(0.02, 0.40, 0.20, 0.30, 0.01);
  const LossStats s = measure("loss state 2% 40% 20% 30% 1%", 1'000'000);
  EXPECT_NEAR(s.rate, theory.rate, 0.03 * theory.rate);
  EXPECT_NEAR(s.mean_burst, theory.mean_burst, 0.03 * theory.mean_burst);
  EXPECT_GT(theory.mean_burst, 1.4 / (1.0 - theory.rate));  // bursty, unlike Bernoulli
}

TEST(LossModels, FourStateWithTcsDefaultsIsBernoulli) {
  const LossStats s = measure("loss state 5%", 200'000);
  EXPECT_NEAR(s.rate, 0.05, 0.002);
  EXPECT_NEAR(s.mean_burst, 1.0 / 0.95, 0.02);
}

TEST(LossModels, GilbertElliottReachesItsStationaryRateAndBurstLength) {
  const LossStats theory = gilbert_elliott_theory(0.02, 0.20, 0.90, 0.01);
  const LossStats s = measure("loss gemodel 2% 20% 90% 1%", 1'000'000);
  EXPECT_NEAR(s.rate, theory.rate, 0.03 * theory.rate);
  EXPECT_NEAR(s.mean_burst, theory.mean_burst, 0.03 * theory.mean_burst);
  // Simple Gilbert (1-H = 100 %, 1-K = 0): rate P / (P + R), bursts 1 / R long.
  const LossStats simple = measure("loss gemodel 1% 25%", 1'000'000);
  EXPECT_NEAR(simple.rate, 0.01 / 0.26, 0.03 * 0.01 / 0.26);
  EXPECT_NEAR(simple.mean_burst, 4.0, 0.12);
}

TEST(LossModels, GilbertElliottWithTcsDefaultsIsBernoulli) {
  const LossStats s = measure("loss gemodel 5%", 200'000);
  EXPECT_NEAR(s.rate, 0.05, 0.002);
  EXPECT_NEAR(s.mean_burst, 1.0 / 0.95, 0.02);
}

TEST(LossModels, CorrelationLengthensBursts) {
  // At 50 % the correlated values stay symmetric about 1/2, so the rate is kept
  // and only the bursts grow (from 2 to about 2.8 at 50 % correlation).
  const LossStats plain = measure("loss 50%", 200'000);
  const LossStats correlated = measure("loss 50% 50%", 200'000);
  EXPECT_NEAR(plain.rate, 0.5, 0.005);
  EXPECT_NEAR(correlated.rate, 0.5, 0.005);
  EXPECT_NEAR(plain.mean_burst, 2.0, 0.03);
  EXPECT_GT(correlated.mean_burst, 1.3 * plain.mean_burst);
}

TEST(LossModels, CorrelationLowersASmallLossRateAsInTc) {
  // tc's correlated random narrows the values towards 1/2, so far fewer fall
  // below a small P: "loss 20% 50%" loses about 3 %, "loss 1% 25%" almost nothing.
  const LossStats plain = measure("loss 20%", 200'000);
  const LossStats correlated = measure("loss 20% 50%", 200'000);
  EXPECT_NEAR(plain.rate, 0.2, 0.004);
  EXPECT_LT(correlated.rate, 0.25 * plain.rate);
  EXPECT_GT(correlated.rate, 0.0);
  EXPECT_LT(measure("loss 1% 25%", 200'000).rate, 1e-4);
}

TEST(LossModels, ProbabilityClampsPercentages) {
  EXPECT_EQ(probability(50.0), 0.5);
  EXPECT_EQ(probability(-1.0), 0.0);
  EXPECT_EQ(probability(250.0), 1.0);
}

}  // namespace
}  // namespace ffteleop::netem
