// The stand-in haptic device's scripted force (tests/support/standin_device.cpp,
// docs/operator-sources.md): a ramp from 0 to `ramp_to_n` over `ramp_s`,
// then `ramp_to_n` + a sine of `amplitude_n` at `frequency_hz`. Shared with
// the live test that compares the slave's applied commands against it.
#pragma once

#include <cmath>
#include <numbers>

namespace ffteleop::testing {

struct StandinScript {
  double ramp_s = 1.0;
  double ramp_to_n = 0.002;
  double amplitude_n = 0.001;
  double frequency_hz = 2.0;

  // Fh, Ḟh, F̈h at t seconds after the device's first sample.
  void at(double t, double& f, double& f_dot, double& f_ddot) const {
    if (t < ramp_s) {
      f = ramp_to_n * t / ramp_s;
      f_dot = ramp_to_n / ramp_s;
      f_ddot = 0.0;
      return;
    }
    const double w = 2.0 * std::numbers::pi * frequency_hz;
    const double u = t - ramp_s;
    f = ramp_to_n + amplitude_n * std::sin(w * u);
    f_dot = amplitude_n * w * std::cos(w * u);
    f_ddot = -amplitude_n * w * w * std::sin(w * u);
  }
};

}  // namespace ffteleop::testing
