#include "common/core/model/external_device_source.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ffteleop {

namespace {

std::int64_t to_ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

}  // namespace

ExternalDeviceSource::ExternalDeviceSource(const SafetyParams& limits, double stale_timeout_s,
                                           std::size_t derivative_window)
    : limits_(limits),
      stale_timeout_s_(stale_timeout_s),
      window_(derivative_window),
      streams_(stale_timeout_s) {
  if (!(stale_timeout_s > 0.0) || !std::isfinite(stale_timeout_s)) {
    throw std::invalid_argument("external device: the stale timeout must be > 0 s");
  }
  if (derivative_window < 3 || derivative_window > kMaxWindow) {
    throw std::invalid_argument("external device: the derivative window must be 3 to 64 samples");
  }
}

void ExternalDeviceSource::reset() {
  *this = ExternalDeviceSource(limits_, stale_timeout_s_, window_);
}

RejectReason ExternalDeviceSource::push(const OperatorForceSample& s) {
  const double received_t_s = last_output_t_s_;
  RejectReason reason = RejectReason::kNone;
  const bool finite =
      std::isfinite(s.force_n) &&
      (!s.has_derivatives || (std::isfinite(s.force_dot_nps) && std::isfinite(s.force_ddot_nps2)));
  if (!finite) {
    reason = RejectReason::kNonFinite;
  } else if (std::abs(s.force_n) > limits_.max_abs_operator_force_n ||
             (s.has_derivatives &&
              (std::abs(s.force_dot_nps) > limits_.max_abs_operator_force_rate_nps ||
               std::abs(s.force_ddot_nps2) > limits_.max_abs_operator_force_accel_nps2))) {
    reason = RejectReason::kOutOfRange;
  } else if (count_ > 0 && s.device_id == history_device_ &&
             streams_.current_stream() == s.device_id && s.seq > streams_.last_accepted_seq() &&
             s.stamp_ns <= stamps_[head_]) {
    // A newer sample of the same device sampled no later than the last one.
    reason = RejectReason::kStaleStamp;
  } else {
    reason = streams_.check(s.device_id, s.seq, to_ns(received_t_s));
  }
  if (reason != RejectReason::kNone) {
    ++counts_[static_cast<int>(reason)];
    return reason;
  }

  // A new device, or the same one after a silence: the derivatives start afresh.
  const bool resumed = have_newest_ && !pending_ && received_t_s - newest_t_s_ > stale_timeout_s_;
  if (s.device_id != history_device_ || resumed) {
    count_ = 0;
    history_device_ = s.device_id;
  }
  head_ = (head_ + 1) % window_;
  stamps_[head_] = s.stamp_ns;
  forces_[head_] = s.force_n;
  count_ = std::min(count_ + 1, window_);

  newest_.force_n = s.force_n;
  newest_.phase = OperatorPhase::kMove;
  if (s.has_derivatives) {
    newest_.force_dot_nps = s.force_dot_nps;
    newest_.force_ddot_nps2 = s.force_ddot_nps2;
  } else {
    double dot = 0.0, ddot = 0.0;
    estimate_derivatives(dot, ddot);
    const double dot_max = limits_.max_abs_operator_force_rate_nps;
    const double ddot_max = limits_.max_abs_operator_force_accel_nps2;
    if (std::abs(dot) > dot_max || std::abs(ddot) > ddot_max) ++saturated_;
    newest_.force_dot_nps = std::clamp(dot, -dot_max, dot_max);
    newest_.force_ddot_nps2 = std::clamp(ddot, -ddot_max, ddot_max);
  }
  have_newest_ = true;
  pending_ = true;
  return RejectReason::kNone;
}

void ExternalDeviceSource::estimate_derivatives(double& force_dot, double& force_ddot) const {
  force_dot = 0.0;
  force_ddot = 0.0;
  if (count_ < 2) return;
  const std::int64_t t_new = stamps_[head_];
  const double f_new = forces_[head_];
  const std::size_t oldest = (head_ + window_ - (count_ - 1)) % window_;
  const double span_s = static_cast<double>(t_new - stamps_[oldest]) * 1e-9;
  if (count_ == 2) {
    force_dot = (f_new - forces_[oldest]) / span_s;
    return;
  }
  // Least squares f(τ) ≈ c0 + c1 τ + c2 τ² on τ = (t - t_new) / span in
  // [-1, 0] (scaled for conditioning), forces relative to the newest.
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, r0 = 0, r1 = 0, r2 = 0;
  for (std::size_t j = 0; j < count_; ++j) {
    const std::size_t k = (head_ + window_ - j) % window_;
    const double tau = static_cast<double>(stamps_[k] - t_new) * 1e-9 / span_s;
    const double f = forces_[k] - f_new;
    const double tau2 = tau * tau;
    s0 += 1.0;
    s1 += tau;
    s2 += tau2;
    s3 += tau2 * tau;
    s4 += tau2 * tau2;
    r0 += f;
    r1 += f * tau;
    r2 += f * tau2;
  }
  // Cramer's rule on the symmetric 3x3 normal equations [s0 s1 s2; s1 s2 s3; s2 s3 s4].
  const double det = s0 * (s2 * s4 - s3 * s3) - s1 * (s1 * s4 - s3 * s2) + s2 * (s1 * s3 - s2 * s2);
  if (!(std::abs(det) > 0.0)) return;
  const double det1 =
      s0 * (r1 * s4 - s3 * r2) - r0 * (s1 * s4 - s3 * s2) + s2 * (s1 * r2 - r1 * s2);
  const double det2 =
      s0 * (s2 * r2 - r1 * s3) - s1 * (s1 * r2 - r1 * s2) + r0 * (s1 * s3 - s2 * s2);
  force_dot = det1 / det / span_s;
  force_ddot = 2.0 * det2 / det / (span_s * span_s);
}

OperatorOutput ExternalDeviceSource::output(double t_s, const OperatorPerception& /*seen*/) {
  last_output_t_s_ = t_s;
  if (pending_) newest_t_s_ = t_s;
  pending_ = false;
  const bool fresh = have_newest_ && t_s - newest_t_s_ <= stale_timeout_s_;
  if (!fresh) {
    if (!stale_) ++stale_transitions_;
    stale_ = true;
    return OperatorOutput{};
  }
  stale_ = false;
  return newest_;
}

}  // namespace ffteleop
