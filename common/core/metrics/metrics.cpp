#include "common/core/metrics/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

MetricsConfig MetricsConfig::from_scenario(const Scenario& scenario) {
  MetricsConfig c;
  c.desired_velocity_mps = scenario.operator_model.desired_velocity_mps;
  c.puncture_position_m = scenario.environment.tissue_depth_m;
  c.contact_position_m = scenario.environment.wall_position_m;
  return c;
}

namespace {

void raise_max(std::optional<double>& slot, double value) {
  slot = slot ? std::max(*slot, value) : value;
}

// Tracks when the current run of in-band samples started.
void track_band(std::optional<double>& since, bool in_band, double t_s) {
  if (!in_band) {
    since.reset();
  } else if (!since) {
    since = t_s;
  }
}

}  // namespace

void MetricsAccumulator::add(const MetricsSample& x) {
  if (!std::isfinite(x.position_m) || !std::isfinite(x.velocity_mps) ||
      !std::isfinite(x.measured_force_n) || !std::isfinite(x.control_force_n)) {
    m_.finite = false;
    return;
  }
  const double v_des = c_.desired_velocity_mps;
  last_t_s_ = x.t_s;

  // Rise time: the earliest t after which ẋ stays in band for rise_hold_s.
  if (!m_.rise_time_s) {
    track_band(in_rise_band_since_s_,
               std::abs(x.velocity_mps - v_des) <= c_.rise_band * std::abs(v_des), x.t_s);
    if (in_rise_band_since_s_ && x.t_s - *in_rise_band_since_s_ >= c_.rise_hold_s) {
      m_.rise_time_s = in_rise_band_since_s_;
    }
  }

  if (!m_.puncture_time_s && x.position_m >= c_.puncture_position_m) m_.puncture_time_s = x.t_s;
  if (!m_.contact_time_s && x.position_m >= c_.contact_position_m) m_.contact_time_s = x.t_s;

  if (m_.puncture_time_s && !m_.contact_time_s) {
    raise_max(m_.max_velocity_after_puncture_mps, x.velocity_mps);
  }
  if (m_.contact_time_s) {
    raise_max(m_.peak_contact_force_n, x.measured_force_n);
    if (x.t_s - *m_.contact_time_s <= c_.impact_window_s) {
      raise_max(m_.impact_force_n, x.measured_force_n);
    }
    const double speed = std::abs(x.velocity_mps);
    track_band(settled_since_s_, speed <= c_.settle_band * std::abs(v_des), x.t_s);
    track_band(settled_wide_since_s_, speed <= c_.settle_band_wide * std::abs(v_des), x.t_s);
  }

  if (have_previous_) m_.control_tv_n += std::abs(x.control_force_n - previous_fc_n_);
  previous_fc_n_ = x.control_force_n;
  have_previous_ = true;
  m_.max_abs_fc_dot_nps = std::max(m_.max_abs_fc_dot_nps, std::abs(x.control_force_dot_nps));
  m_.max_abs_fc_n = std::max(m_.max_abs_fc_n, std::abs(x.control_force_n));
  m_.max_abs_velocity_mps = std::max(m_.max_abs_velocity_mps, std::abs(x.velocity_mps));
  m_.final_measured_force_n = x.measured_force_n;

  const double force_error = x.measured_force_n - x.desired_force_n;
  if (std::isfinite(force_error)) {
    force_error_sq_sum_ += force_error * force_error;
    ++force_error_count_;
    if (m_.contact_time_s) {
      contact_error_sq_sum_ += force_error * force_error;
      ++contact_error_count_;
    }
  }
  if (std::isfinite(x.position_drift_m)) {
    raise_max(m_.max_abs_position_drift_m, std::abs(x.position_drift_m));
  }
  if (std::isfinite(x.dissipated_energy_j)) m_.dissipated_energy_j = x.dissipated_energy_j;
}

Metrics MetricsAccumulator::result() const {
  Metrics m = m_;
  m.duration_s = last_t_s_;
  if (m.max_velocity_after_puncture_mps) {
    m.puncture_overshoot_mps = *m.max_velocity_after_puncture_mps - c_.desired_velocity_mps;
  }
  if (m.contact_time_s && m.finite) {
    if (settled_since_s_) m.collision_settling_s = *settled_since_s_ - *m.contact_time_s;
    if (settled_wide_since_s_)
      m.collision_settling_20_s = *settled_wide_since_s_ - *m.contact_time_s;
  }
  if (force_error_count_ > 0) {
    m.force_error_rms_n = std::sqrt(force_error_sq_sum_ / static_cast<double>(force_error_count_));
  }
  if (contact_error_count_ > 0) {
    m.contact_force_error_rms_n =
        std::sqrt(contact_error_sq_sum_ / static_cast<double>(contact_error_count_));
  }
  if (!m.finite) {
    m.rise_time_s.reset();
  }
  return m;
}

}  // namespace ffteleop
