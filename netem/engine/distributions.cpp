#include "netem/engine/distributions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace ffteleop::netem {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double clip(double t) { return std::clamp(t, kTableMin, kTableMax); }

// iproute2 netem/pareto.c: 1/U^(1/a) - 1.5, times 4/3, with a = 3; its U runs
// from 1 down, so the table index (our p) maps to U = 1 - p.
double pareto_unclipped(double p) {
  const double u = 1.0 - p;
  if (u <= 0.0) return kInf;
  return 4.0 / 3.0 * (1.0 / std::cbrt(u) - 1.5);
}

double horner(const double* c, int n, double x) {
  double y = c[0];
  for (int i = 1; i < n; ++i) y = y * x + c[i];
  return y;
}

}  // namespace

std::string_view distribution_name(DelayDistribution distribution) {
  switch (distribution) {
    case DelayDistribution::kUniform:
      return "uniform";
    case DelayDistribution::kNormal:
      return "normal";
    case DelayDistribution::kPareto:
      return "pareto";
    case DelayDistribution::kParetoNormal:
      return "paretonormal";
  }
  return "uniform";
}

std::optional<DelayDistribution> distribution_from_name(std::string_view name) {
  for (DelayDistribution d : {DelayDistribution::kUniform, DelayDistribution::kNormal,
                              DelayDistribution::kPareto, DelayDistribution::kParetoNormal}) {
    if (distribution_name(d) == name) return d;
  }
  return std::nullopt;
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

double normal_quantile(double p) {
  if (!(p > 0.0)) return -kInf;
  if (!(p < 1.0)) return kInf;
  // P. J. Acklam's coefficients (relative error below 1.15e-9).
  static constexpr std::array<double, 6> a = {-3.969683028665376e+01, 2.209460984245205e+02,
                                              -2.759285104469687e+02, 1.383577518672690e+02,
                                              -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr std::array<double, 6> b = {-5.447609879822406e+01, 1.615858368580409e+02,
                                              -1.556989798598866e+02, 6.680131188771972e+01,
                                              -1.328068155288572e+01, 1.0};
  static constexpr std::array<double, 6> c = {-7.784894002430293e-03, -3.223964580411365e-01,
                                              -2.400758277161838e+00, -2.549732539343734e+00,
                                              4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr std::array<double, 5> d = {7.784695709041462e-03, 3.224671290700398e-01,
                                              2.445134137142996e+00, 3.754408661907416e+00, 1.0};
  constexpr double kLow = 0.02425;
  double x = 0.0;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = horner(c.data(), 6, q) / horner(d.data(), 5, q);
  } else if (p <= 1.0 - kLow) {
    const double q = p - 0.5;
    const double r = q * q;
    x = horner(a.data(), 6, r) * q / horner(b.data(), 6, r);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -horner(c.data(), 6, q) / horner(d.data(), 5, q);
  }
  // One Halley step on Phi(x) - p brings it to full double precision.
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(2.0 * std::numbers::pi) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

double distribution_quantile(DelayDistribution distribution, double p) {
  switch (distribution) {
    case DelayDistribution::kUniform:
      return 2.0 * p - 1.0;
    case DelayDistribution::kNormal:
      return clip(normal_quantile(p));
    case DelayDistribution::kPareto:
      return clip(pareto_unclipped(p));
    case DelayDistribution::kParetoNormal:
      return clip((clip(normal_quantile(p)) + 3.0 * clip(pareto_unclipped(p))) / 4.0);
  }
  return 0.0;
}

Moments distribution_moments(DelayDistribution distribution) {
  // Midpoint rule over p; every t(p) here is bounded, so this converges fast.
  constexpr int kPoints = 1 << 20;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int i = 0; i < kPoints; ++i) {
    const double t = distribution_quantile(distribution, (i + 0.5) / kPoints);
    sum += t;
    sum_sq += t * t;
  }
  const double mean = sum / kPoints;
  return Moments{mean, std::sqrt(std::max(0.0, sum_sq / kPoints - mean * mean))};
}

}  // namespace ffteleop::netem
