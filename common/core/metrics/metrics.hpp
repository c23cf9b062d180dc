// The paper's results as numbers (docs/model.md §8): one implementation, used by
// the simulator, the live report, the sweeps and the tests. Streaming: it sees
// each control step once and stores nothing per step.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

struct MetricsSample {
  double t_s = 0.0;
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double measured_force_n = 0.0;
  double control_force_n = 0.0;
  double control_force_dot_nps = 0.0;
  // Transparency (docs/passivity.md, "Transparency"). NaN: not known here
  // (a live slave's recording has no master position); the metric is then absent.
  double desired_force_n = 0.0;  // Fd, what the inner loop tracks
  double position_drift_m = std::numeric_limits<double>::quiet_NaN();  // hand − received x
  // Energy the passivity controllers have burnt so far (cumulative, both
  // ports as far as known).
  double dissipated_energy_j = 0.0;
};

struct Metrics {
  std::optional<double> rise_time_s;
  std::optional<double> puncture_time_s;
  std::optional<double> contact_time_s;
  std::optional<double> max_velocity_after_puncture_mps;
  std::optional<double> puncture_overshoot_mps;
  std::optional<double> impact_force_n;
  std::optional<double> peak_contact_force_n;
  std::optional<double> collision_settling_s;
  std::optional<double> collision_settling_20_s;
  double final_measured_force_n = 0.0;
  double control_tv_n = 0.0;
  double max_abs_fc_dot_nps = 0.0;
  double max_abs_fc_n = 0.0;
  double max_abs_velocity_mps = 0.0;  // over the whole run (divergence)
  double duration_s = 0.0;
  bool finite = true;  // false if the run produced a non-finite value
  // Transparency (docs/passivity.md, "Transparency").
  double force_error_rms_n = 0.0;                   // RMS of Fm − Fd over the run
  std::optional<double> contact_force_error_rms_n;  // ... from first contact with the wall
  std::optional<double> max_abs_position_drift_m;   // |hand − received x|, where known
  double dissipated_energy_j = 0.0;                 // by the passivity controllers
};

struct MetricsConfig {
  double desired_velocity_mps = 0.001;
  double puncture_position_m = 0.0075;
  double contact_position_m = 0.015;
  double rise_band = 0.1;         // |ẋ − v_des| ≤ rise_band·v_des
  double rise_hold_s = 2.0;       // ... for this long
  double settle_band = 0.05;      // |ẋ| ≤ settle_band·v_des to the end
  double settle_band_wide = 0.2;  // collision_settling_20_s
  double impact_window_s = 0.5;

  static MetricsConfig from_scenario(const Scenario& scenario);
};

class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(const MetricsConfig& config) : c_(config) {}

  void add(const MetricsSample& sample);
  Metrics result() const;

 private:
  MetricsConfig c_;
  Metrics m_;
  bool have_previous_ = false;
  double previous_fc_n_ = 0.0;
  double last_t_s_ = 0.0;
  double force_error_sq_sum_ = 0.0;
  std::int64_t force_error_count_ = 0;
  double contact_error_sq_sum_ = 0.0;
  std::int64_t contact_error_count_ = 0;
  std::optional<double> in_rise_band_since_s_;
  // Start of the current run of samples inside each settling band (after contact).
  std::optional<double> settled_since_s_;
  std::optional<double> settled_wide_since_s_;
};

}  // namespace ffteleop
