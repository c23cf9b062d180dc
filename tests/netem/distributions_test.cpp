// Delay distributions: 100k seeded draws of "delay 100ms 10ms distribution X"
// through the engine, against the targets of distributions.hpp, and a
// one-sample Kolmogorov-Smirnov test against each analytic CDF.
#include "netem/engine/distributions.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

#include "netem/engine/impairment_engine.hpp"
#include "netem/engine/spec_parser.hpp"

namespace ffteleop::netem {
namespace {

constexpr int kDraws = 100'000;
constexpr double kMu = 100e6;    // ns
constexpr double kSigma = 10e6;  // ns
constexpr std::int64_t kPeriodNs = 1'000'000;

// Standardized delays t = (delay - mu) / sigma of kDraws samples sent at 1 kHz.
std::vector<double> draws(const std::string& spec) {
  ImpairmentEngine engine(parse_spec(spec));
  std::vector<double> t;
  t.reserve(kDraws);
  for (int i = 0; i < kDraws; ++i) {
    const std::int64_t now = i * kPeriodNs;
    const Decision d = engine.decide(now, 100);
    t.push_back((static_cast<double>(d.release_ns[0] - now) - kMu) / kSigma);
  }
  return t;
}

double mean_of(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double std_of(const std::vector<double>& x) {
  const double m = mean_of(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

// Kolmogorov-Smirnov D of the sample against F; `left` is F's left limit,
// which differs from F only where F jumps (the clip of the 16-bit tables).
double ks_statistic(std::vector<double> x, const std::function<double(double)>& cdf,
                    const std::function<double(double)>& left) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    d = std::max(d, static_cast<double>(i + 1) / n - cdf(x[i]));
    d = std::max(d, left(x[i]) - static_cast<double>(i) / n);
  }
  return d;
}

double ks_critical() { return 1.36 / std::sqrt(static_cast<double>(kDraws)); }  // alpha = 0.05

// Delays are whole nanoseconds: a value within a few ns of the clip is the clip.
constexpr double kAtClip = kTableMax - 1e-6;

// Pareto of iproute2's pareto.c: t = 4/3 (X - 1.5), X ~ Pareto(shape 3, scale 1),
// so P(t <= x) = 1 - (1.5 + 0.75 x)^-3 for x >= -2/3, and 1 from the clip on.
double pareto_continuous(double x) {
  const double y = 1.5 + 0.75 * x;
  return y <= 1.0 ? 0.0 : 1.0 - 1.0 / (y * y * y);
}

TEST(Distributions, NormalQuantileInvertsTheCdf) {
  double worst = 0.0;
  for (int i = 1; i < 100'000; ++i) {
    const double p = i / 100'000.0;
    worst = std::max(worst, std::abs(normal_cdf(normal_quantile(p)) - p));
  }
  EXPECT_LT(worst, 1e-14);
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-13);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-9);
}

TEST(Distributions, QuantilesAreMonotoneAndClippedLikeTcsTables) {
  for (DelayDistribution d : {DelayDistribution::kUniform, DelayDistribution::kNormal,
                              DelayDistribution::kPareto, DelayDistribution::kParetoNormal}) {
    double last = -10.0;
    for (int i = 0; i <= 10'000; ++i) {
      const double t = distribution_quantile(d, i / 10'000.0);
      EXPECT_GE(t, last) << distribution_name(d) << " at " << i;
      EXPECT_GE(t, kTableMin);
      EXPECT_LE(t, kTableMax);
      last = t;
    }
  }
  // pareto.c's table starts at 1/1^(1/3) - 1.5 = -0.5, times 4/3.
  EXPECT_DOUBLE_EQ(distribution_quantile(DelayDistribution::kPareto, 0.0), -2.0 / 3.0);
}

TEST(Distributions, MomentsMatchTheDocumentedTargets) {
  // Pareto analytically: with Xc the clip of X, E[min(X, Xc)] = 1.5 - 0.5 / Xc^2 and
  // E[min(X, Xc)^2] = 3 - 2 / Xc.
  const double xc = 1.5 + 0.75 * kTableMax;
  const double e1 = 1.5 - 0.5 / (xc * xc);
  const double e2 = 3.0 - 2.0 / xc;
  const Moments pareto = distribution_moments(DelayDistribution::kPareto);
  EXPECT_NEAR(pareto.mean, 4.0 / 3.0 * (e1 - 1.5), 1e-6);
  EXPECT_NEAR(pareto.std, 4.0 / 3.0 * std::sqrt(e2 - e1 * e1), 1e-6);
  EXPECT_NEAR(pareto.mean, -0.0329, 1e-4);
  EXPECT_NEAR(pareto.std, 0.8209, 1e-4);
  const Moments uniform = distribution_moments(DelayDistribution::kUniform);
  EXPECT_NEAR(uniform.mean, 0.0, 1e-7);
  EXPECT_NEAR(uniform.std, 1.0 / std::sqrt(3.0), 1e-6);
  const Moments normal = distribution_moments(DelayDistribution::kNormal);
  EXPECT_NEAR(normal.mean, 0.0, 1e-7);
  EXPECT_NEAR(normal.std, 1.0, 1e-4);  // the +-4 clip takes 6e-5
  const Moments paretonormal = distribution_moments(DelayDistribution::kParetoNormal);
  EXPECT_NEAR(paretonormal.mean, -0.0247, 1e-4);
  EXPECT_NEAR(paretonormal.std, 0.8349, 1e-4);
}

struct DistributionCase {
  std::string name;
  double mean;  // of t
  double std;
  std::function<double(double)> cdf;
  std::function<double(double)> left;
};

std::vector<DistributionCase> cases() {
  // paretonormal has no closed-form CDF: invert its (monotone) quantile function.
  const auto paretonormal_cdf = [](double x) {
    double lo = 0.0;
    double hi = 1.0;
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      (distribution_quantile(DelayDistribution::kParetoNormal, mid) <= x ? lo : hi) = mid;
    }
    return lo;
  };
  const double xc = 1.5 + 0.75 * kTableMax;
  const double e1 = 1.5 - 0.5 / (xc * xc);
  const double e2 = 3.0 - 2.0 / xc;
  const auto uniform_cdf = [](double x) { return std::clamp((x + 1.0) / 2.0, 0.0, 1.0); };
  const auto pareto_cdf = [](double x) { return x >= kAtClip ? 1.0 : pareto_continuous(x); };
  const auto pareto_left = [](double x) { return pareto_continuous(std::min(x, kTableMax)); };
  return {
      {"uniform", 0.0, 1.0 / std::sqrt(3.0), uniform_cdf, uniform_cdf},
      {"normal", 0.0, 1.0, normal_cdf, normal_cdf},
      {"pareto", 4.0 / 3.0 * (e1 - 1.5), 4.0 / 3.0 * std::sqrt(e2 - e1 * e1), pareto_cdf,
       pareto_left},
      {"paretonormal", -0.024692, 0.834936, paretonormal_cdf, paretonormal_cdf},
  };
}

TEST(Distributions, DrawsMatchMeanStdAndPassKolmogorovSmirnov) {
  for (const DistributionCase& c : cases()) {
    const std::vector<double> t = draws("delay 100ms 10ms distribution " + c.name);
    // Standard errors at n = 1e5: mean about 0.003, std about 0.002-0.004.
    EXPECT_NEAR(mean_of(t), c.mean, 0.012) << c.name;
    EXPECT_NEAR(std_of(t), c.std, 0.02 * c.std) << c.name;
    EXPECT_LT(ks_statistic(t, c.cdf, c.left), ks_critical()) << c.name;
  }
}

TEST(Distributions, UniformIsTheDefaultWithinDelayPlusMinusJitter) {
  const std::vector<double> t = draws("delay 100ms 10ms");
  EXPECT_GE(*std::min_element(t.begin(), t.end()), -1.0);
  EXPECT_LT(*std::max_element(t.begin(), t.end()), 1.0);
  EXPECT_LT(ks_statistic(t, cases()[0].cdf, cases()[0].left), ks_critical());
}

TEST(Distributions, DelayCorrelationIsTcsWeakOne) {
  // next = (1 - rho) u + rho last is an AR(1) with lag-1 correlation rho, whose
  // values have variance (1 - rho) / (1 + rho) of the uncorrelated one: at 50 %,
  // the uniform jitter's std shrinks from 1/sqrt(3) to 1/3.
  const std::vector<double> t = draws("delay 100ms 10ms 50%");
  const double m = mean_of(t);
  double lag1 = 0.0;
  double var = 0.0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    lag1 += (t[i] - m) * (t[i + 1] - m);
    var += (t[i] - m) * (t[i] - m);
  }
  EXPECT_NEAR(lag1 / var, 0.5, 0.02);
  EXPECT_NEAR(std_of(t), 1.0 / 3.0, 0.01);
}

}  // namespace
}  // namespace ffteleop::netem
