// The bare 1 kHz loop the slave's period jitter is compared with: the same
// PeriodicTimer and real-time options, and no work. Usage:
//   loop_jitter_baseline SECONDS [--rt] [--cpu N]
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "common/edge/rt/realtime.hpp"
#include "tests/bench/jitter_stats.hpp"

int main(int argc, char** argv) {
  using namespace ffteleop;
  if (argc < 2) {
    std::cerr << "usage: loop_jitter_baseline SECONDS [--rt] [--cpu N]\n";
    return 2;
  }
  const double seconds = std::atof(argv[1]);
  rt::RtOptions options;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rt") == 0) options.enabled = true;
    if (std::strcmp(argv[i], "--cpu") == 0 && i + 1 < argc) options.cpu = std::atoi(argv[++i]);
  }
  for (const std::string& w : rt::apply_rt_options(options)) std::cerr << "warning: " << w << "\n";
  constexpr std::int64_t kPeriodNs = 1'000'000;
  const auto n = static_cast<std::size_t>(seconds * 1000);
  std::vector<std::int64_t> wake_ns;
  wake_ns.reserve(n);
  rt::PeriodicTimer timer(kPeriodNs);
  for (std::size_t i = 0; i < n; ++i) {
    timer.wait();
    wake_ns.push_back(rt::realtime_ns());  // the clock the slave stamps its steps with
  }
  bench::print_jitter("bare", wake_ns, kPeriodNs);
  return 0;
}
