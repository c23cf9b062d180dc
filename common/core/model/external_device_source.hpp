// An external haptic device as an OperatorSource (docs/operator-sources.md,
// "External devices"). The edge takes the device's samples off DDS (topic
// `ffteleop/operator_force`) and push()es them in; output() returns the
// newest accepted one. Pure: a sample pushed counts as received at the time
// of the next output() (the tick that follows the take), so the source has
// one time line, output()'s t_s, whoever keeps it (the master's site).
//
// Validation, as for the other streams (docs/reliability.md): finite values,
// |Fh|, |Ḟh|, |F̈h| within the scenario's safety limits (the slave would
// refuse a command beyond them), and one device stream at a time whose seq
// grows (StreamTracker with device_id as the stream identity: a restarted
// driver draws a new device_id). Within a stream the device's stamps must
// grow too: they are the sampling instants the derivatives are computed on.
//
// Stale: no accepted sample for longer than `stale_timeout_s` (the master
// uses safety.command_timeout_s), or none yet. Then output() commands zero
// force with zero derivatives: an operator who lets go, or a driver that
// dies, must not leave a force commanded. stale() tells the master to report
// it; a sample arriving again resumes at once.
//
// Derivatives. A device that sends Ḟh and F̈h (has_derivatives) is taken at
// its word. Otherwise they come from a least-squares quadratic over the last
// `derivative_window` samples (on the device's stamps), evaluated at the
// newest sample: an endpoint Savitzky-Golay filter. Not the profile's
// spline: at the newest sample a spline has no future samples, and its end
// derivatives are then one-sided differences whose noise grows as 1/h for Ḟh
// and 1/h² for F̈h (0.1 mN of noise at 1 kHz is ~250 N/s² on a second
// difference, a hundred times the paper operator's peak F̈h). The fit is
// exact for quadratics; on smoother forces it lags by about half the window
// (measured in tests/unit/operator_source_test.cpp). Estimated derivatives
// beyond the safety limits are saturated to them (counted).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "common/core/model/operator_source.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// One sample of a device (the IDL's OperatorForce, docs/operator-sources.md).
struct OperatorForceSample {
  std::uint64_t device_id = 0;  // the driver's incarnation, never 0
  std::uint64_t seq = 0;        // +1 per sample, from 1
  std::int64_t stamp_ns = 0;    // the device's sampling instant (its clock)
  double force_n = 0.0;
  double force_dot_nps = 0.0;    // used only when has_derivatives
  double force_ddot_nps2 = 0.0;  // used only when has_derivatives
  bool has_derivatives = false;
};

class ExternalDeviceSource final : public OperatorSource {
 public:
  static constexpr std::size_t kMaxWindow = 64;

  // derivative_window in [3, kMaxWindow]; stale_timeout_s > 0 (else
  // std::invalid_argument).
  ExternalDeviceSource(const SafetyParams& limits, double stale_timeout_s,
                       std::size_t derivative_window = 16);

  // Checks one sample received since the last output() (one device stream at
  // a time: the current device is fresh as of the last output()'s t_s); an
  // accepted one becomes the newest. No allocation.
  RejectReason push(const OperatorForceSample& sample);

  void reset() override;
  OperatorOutput output(double t_s, const OperatorPerception& seen) override;
  void step(double, const OperatorPerception&, double) override {}

  // As of the last output(): true when it commanded zero for want of fresh
  // samples (also before the first).
  bool stale() const { return stale_; }
  bool ever_received() const { return have_newest_; }
  std::uint64_t rejected(RejectReason reason) const { return counts_[static_cast<int>(reason)]; }
  // Times output() went from fresh to stale.
  std::uint64_t stale_transitions() const { return stale_transitions_; }
  std::uint64_t saturated_derivatives() const { return saturated_; }
  std::uint64_t current_device() const { return streams_.current_stream(); }
  // The newest accepted sample's output (derivatives as estimated).
  const OperatorOutput& newest() const { return newest_; }

 private:
  void estimate_derivatives(double& force_dot, double& force_ddot) const;

  SafetyParams limits_;
  double stale_timeout_s_;
  std::size_t window_;
  StreamTracker streams_;
  std::array<std::uint64_t, kRejectReasonCount> counts_{};

  // The last samples of the current device, a ring: stamps (ns) and forces.
  std::array<std::int64_t, kMaxWindow> stamps_{};
  std::array<double, kMaxWindow> forces_{};
  std::size_t count_ = 0;  // valid entries, <= window_
  std::size_t head_ = 0;   // index of the newest
  std::uint64_t history_device_ = 0;

  bool have_newest_ = false;
  bool pending_ = false;  // accepted since the last output(): received at its t_s
  double last_output_t_s_ = 0.0;
  double newest_t_s_ = 0.0;
  OperatorOutput newest_;
  bool stale_ = true;
  std::uint64_t stale_transitions_ = 0;
  std::uint64_t saturated_ = 0;
};

}  // namespace ffteleop
