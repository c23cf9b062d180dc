#include "common/core/model/force_profile_source.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace ffteleop {

namespace {

// Solves the tridiagonal system (sub a, diagonal b, super c, right side d) in
// place by the Thomas algorithm; the solution is left in d. Every system
// below is strictly diagonally dominant, so no pivoting is needed.
void solve_tridiagonal(std::vector<double>& a, std::vector<double>& b, std::vector<double>& c,
                       std::vector<double>& d) {
  const std::size_t n = d.size();
  for (std::size_t i = 1; i < n; ++i) {
    const double w = a[i] / b[i - 1];
    b[i] -= w * c[i - 1];
    d[i] -= w * d[i - 1];
  }
  d[n - 1] /= b[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) d[i] = (d[i] - c[i] * d[i + 1]) / b[i];
}

}  // namespace

ForceProfileSource::ForceProfileSource(std::span<const ForceProfileSample> samples, SplineEnd end) {
  const std::size_t n = samples.size();
  if (n == 0) throw std::invalid_argument("force profile: no samples");
  t_.resize(n);
  y_.resize(n);
  m_.assign(n, 0.0);
  phase_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ForceProfileSample& s = samples[i];
    if (!std::isfinite(s.t_s) || !std::isfinite(s.force_n)) {
      throw std::invalid_argument("force profile: sample " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(s.t_s > samples[i - 1].t_s)) {
      throw std::invalid_argument("force profile: sample " + std::to_string(i) +
                                  ": t does not increase strictly");
    }
    t_[i] = s.t_s;
    y_[i] = s.force_n;
    phase_[i] = s.phase;
  }
  solve(end);
  find_peaks();
}

void ForceProfileSource::solve(SplineEnd end) {
  const std::size_t n = t_.size();
  if (n == 1) return;  // a constant

  // Second-derivative (moment) form: on [t_i, t_i+1], with M the spline's
  // second derivatives at the samples, continuity of the first derivative at
  // every interior sample gives
  //   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = r_i,
  //   r_i = 6 ((y_{i+1} - y_i) / h_i - (y_i - y_{i-1}) / h_{i-1}).
  auto h = [&](std::size_t i) { return t_[i + 1] - t_[i]; };
  auto r = [&](std::size_t i) {
    return 6.0 * ((y_[i + 1] - y_[i]) / h(i) - (y_[i] - y_[i - 1]) / h(i - 1));
  };
  if (end == SplineEnd::kClampedZero) {
    // n equations: the two ends add S'(t_0) = 0 and S'(t_{n-1}) = 0.
    std::vector<double> a(n, 0.0), b(n), c(n, 0.0), d(n);
    b[0] = 2.0 * h(0);
    c[0] = h(0);
    d[0] = 6.0 * (y_[1] - y_[0]) / h(0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      a[i] = h(i - 1);
      b[i] = 2.0 * (h(i - 1) + h(i));
      c[i] = h(i);
      d[i] = r(i);
    }
    a[n - 1] = h(n - 2);
    b[n - 1] = 2.0 * h(n - 2);
    d[n - 1] = -6.0 * (y_[n - 1] - y_[n - 2]) / h(n - 2);
    solve_tridiagonal(a, b, c, d);
    m_ = std::move(d);
    return;
  }
  if (n == 2) return;  // natural and not-a-knot: the straight line (M = 0)
  if (end == SplineEnd::kNotAKnot && n == 3) {
    // Not-a-knot on three samples: the parabola through them.
    const double second = 2.0 * ((y_[2] - y_[1]) / h(1) - (y_[1] - y_[0]) / h(0)) / (h(0) + h(1));
    m_.assign(n, second);
    return;
  }
  // Unknowns M_1 .. M_{n-2}.
  const std::size_t k = n - 2;
  std::vector<double> a(k, 0.0), b(k), c(k, 0.0), d(k);
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t i = j + 1;
    a[j] = h(i - 1);
    b[j] = 2.0 * (h(i - 1) + h(i));
    c[j] = h(i);
    d[j] = r(i);
  }
  if (end == SplineEnd::kNotAKnot) {
    // S''' continuous at t_1 and t_{n-2}:
    //   M_0 = ((h0 + h1) M_1 - h0 M_2) / h1, substituted into row 1, and
    //   M_{n-1} likewise into row n-2 (n >= 4: two distinct rows).
    const double h0 = h(0), h1 = h(1);
    b[0] += h0 * (h0 + h1) / h1;
    c[0] -= h0 * h0 / h1;
    const double hp = h(n - 3), hl = h(n - 2);
    b[k - 1] += hl * (hp + hl) / hp;
    a[k - 1] -= hl * hl / hp;
  }
  a[0] = 0.0;
  c[k - 1] = 0.0;
  solve_tridiagonal(a, b, c, d);
  for (std::size_t j = 0; j < k; ++j) m_[j + 1] = d[j];
  if (end == SplineEnd::kNotAKnot) {
    const double h0 = h(0), h1 = h(1);
    m_[0] = ((h0 + h1) * m_[1] - h0 * m_[2]) / h1;
    const double hp = h(n - 3), hl = h(n - 2);
    m_[n - 1] = ((hp + hl) * m_[n - 2] - hl * m_[n - 3]) / hp;
  }
}

void ForceProfileSource::find_peaks() {
  const std::size_t n = t_.size();
  for (std::size_t i = 0; i < n; ++i) {
    peaks_.force_n = std::max(peaks_.force_n, std::abs(y_[i]));
    peaks_.sample_force_n = std::max(peaks_.sample_force_n, std::abs(y_[i]));
    peaks_.force_ddot_nps2 = std::max(peaks_.force_ddot_nps2, std::abs(m_[i]));
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double t0 = t_[i], t1 = t_[i + 1];
    auto consider = [&](double t) {
      if (!(t >= t0 && t <= t1)) return;
      const OperatorOutput o = evaluate(i, std::min(t, std::nextafter(t1, t0)));
      peaks_.force_n = std::max(peaks_.force_n, std::abs(o.force_n));
      peaks_.force_dot_nps = std::max(peaks_.force_dot_nps, std::abs(o.force_dot_nps));
    };
    consider(t0);
    consider(std::nextafter(t1, t0));
    // Ḟh's extremum: where F̈h (linear, M_i to M_{i+1}) crosses zero.
    const double mi = m_[i], mj = m_[i + 1];
    if (mi != mj) consider(t0 + (t1 - t0) * mi / (mi - mj));
    // Fh's extrema: where Ḟh (a quadratic in b = t - t0) crosses zero.
    //   Ḟh(b) = (mj - mi) / (2h) b² + mi b + Ḟh(t0)
    const double h = t1 - t0;
    const double qa = (mj - mi) / (2.0 * h), qb = mi, qc = evaluate(i, t0).force_dot_nps;
    if (qa == 0.0) {
      if (qb != 0.0) consider(t0 - qc / qb);
    } else {
      const double disc = qb * qb - 4.0 * qa * qc;
      if (disc >= 0.0) {
        consider(t0 + (-qb + std::sqrt(disc)) / (2.0 * qa));
        consider(t0 + (-qb - std::sqrt(disc)) / (2.0 * qa));
      }
    }
  }
}

std::size_t ForceProfileSource::interval_from(std::size_t hint, double t_s) const {
  const std::size_t last = t_.size() - 2;  // the last interval
  if (hint > last) hint = last;
  if (t_[hint] <= t_s && t_s < t_[hint + 1]) return hint;
  if (hint < last && t_[hint + 1] <= t_s && t_s < t_[hint + 2]) return hint + 1;
  // t_[0] <= t_s < t_.back(): upper_bound finds the first sample after t_s.
  const auto it = std::upper_bound(t_.begin(), t_.end(), t_s);
  return static_cast<std::size_t>(it - t_.begin()) - 1;
}

OperatorOutput ForceProfileSource::evaluate(std::size_t i, double t_s) const {
  OperatorOutput out;
  const std::size_t n = t_.size();
  if (n == 1 || t_s < t_[0]) {
    out.force_n = y_[0];
    out.phase = phase_[0];
    return out;
  }
  if (t_s >= t_[n - 1]) {
    out.force_n = y_[n - 1];
    out.phase = phase_[n - 1];
    return out;
  }
  const double h = t_[i + 1] - t_[i];
  const double a = t_[i + 1] - t_s;  // distance to the right sample
  const double b = t_s - t_[i];      // ... and from the left one
  const double mi = m_[i], mj = m_[i + 1];
  const double ci = y_[i] / h - mi * h / 6.0;
  const double cj = y_[i + 1] / h - mj * h / 6.0;
  out.force_n = (mi * a * a * a + mj * b * b * b) / (6.0 * h) + ci * a + cj * b;
  out.force_dot_nps = (mj * b * b - mi * a * a) / (2.0 * h) + cj - ci;
  out.force_ddot_nps2 = (mi * a + mj * b) / h;
  out.phase = phase_[i];
  return out;
}

OperatorOutput ForceProfileSource::output(double t_s, const OperatorPerception& /*seen*/) {
  if (t_.size() >= 2 && t_s >= t_[0] && t_s < t_.back()) cursor_ = interval_from(cursor_, t_s);
  return evaluate(cursor_, t_s);
}

OperatorOutput ForceProfileSource::at(double t_s) const {
  if (t_.size() < 2 || t_s < t_[0] || t_s >= t_.back()) return evaluate(0, t_s);
  return evaluate(interval_from(0, t_s), t_s);
}

}  // namespace ffteleop
