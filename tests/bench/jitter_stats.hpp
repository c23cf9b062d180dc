// |period − nominal| statistics of a 1 kHz loop, printed the same way by the
// bare baseline loop and by the slave-recording reader, so a script can put
// them side by side.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace ffteleop::bench {

inline void print_jitter(const char* label, const std::vector<std::int64_t>& wake_ns,
                         std::int64_t period_ns) {
  std::vector<double> error_us;
  int overruns = 0;  // periods longer than two nominal ones: a whole period lost
  for (std::size_t i = 1; i < wake_ns.size(); ++i) {
    const std::int64_t d = wake_ns[i] - wake_ns[i - 1];
    error_us.push_back(std::abs(static_cast<double>(d - period_ns)) * 1e-3);
    if (d > 2 * period_ns) ++overruns;
  }
  if (error_us.empty()) {
    std::printf("%s periods=0\n", label);
    return;
  }
  std::sort(error_us.begin(), error_us.end());
  auto q = [&](double p) { return error_us[static_cast<std::size_t>(p * (error_us.size() - 1))]; };
  std::printf("%s periods=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f overruns=%d\n", label,
              error_us.size(), q(0.5), q(0.99), error_us.back(), overruns);
}

}  // namespace ffteleop::bench
