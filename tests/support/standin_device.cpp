// ffteleop-standin-device: a stand-in for a haptic device's driver
// (docs/operator-sources.md, "How a device driver joins"). It publishes
// ffteleop/operator_force at a fixed rate on a DDS domain: a scripted force,
// a ramp then a sine (tests/support/standin_script.hpp), with or without its
// exact derivatives. For the live tests, and as the smallest example of a
// driver to copy: replace the script by the device's force reading.
//
//   ffteleop-standin-device --domain N [--duration S] [--rate-hz HZ]
//       [--derivatives] [--device-id ID] [--ramp-s S] [--ramp-to-n N]
//       [--amplitude-n N] [--frequency-hz HZ] [--wait-for-master-ms MS]
//       [--log FILE]
//
// --log writes every sample sent as CSV (seq,stamp_ns,force_n). Exits 0 after
// --duration or on SIGINT/SIGTERM, 1 on a DDS error, 2 on a bad option.
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "common/edge/rt/realtime.hpp"
#include "common/edge/rt/stream_id.hpp"
#include "tests/support/standin_script.hpp"

namespace {

struct Options {
  int domain = 0;
  double duration_s = 10.0;
  double rate_hz = 1000.0;
  bool derivatives = false;
  std::uint64_t device_id = 0;  // 0: drawn at start-up
  int wait_for_master_ms = 10000;
  std::string log;
  ffteleop::testing::StandinScript script;
};

[[noreturn]] void usage(const std::string& problem) {
  std::cerr << "ffteleop-standin-device: " << problem
            << "\nusage: ffteleop-standin-device --domain N [--duration S] [--rate-hz HZ] "
               "[--derivatives] [--device-id ID] [--ramp-s S] [--ramp-to-n N] [--amplitude-n N] "
               "[--frequency-hz HZ] [--wait-for-master-ms MS] [--log FILE]\n";
  std::exit(2);
}

double number(const std::string& name, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v)) usage(name + ": not a number: " + text);
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--derivatives") {
      o.derivatives = true;
      continue;
    }
    if (i + 1 >= argc) usage(a + ": missing value");
    const char* v = argv[++i];
    if (a == "--domain") {
      o.domain = static_cast<int>(number(a, v));
    } else if (a == "--duration") {
      o.duration_s = number(a, v);
    } else if (a == "--rate-hz") {
      o.rate_hz = number(a, v);
    } else if (a == "--device-id") {
      o.device_id = static_cast<std::uint64_t>(number(a, v));
    } else if (a == "--ramp-s") {
      o.script.ramp_s = number(a, v);
    } else if (a == "--ramp-to-n") {
      o.script.ramp_to_n = number(a, v);
    } else if (a == "--amplitude-n") {
      o.script.amplitude_n = number(a, v);
    } else if (a == "--frequency-hz") {
      o.script.frequency_hz = number(a, v);
    } else if (a == "--wait-for-master-ms") {
      o.wait_for_master_ms = static_cast<int>(number(a, v));
    } else if (a == "--log") {
      o.log = v;
    } else {
      usage("unknown option " + a);
    }
  }
  if (!(o.rate_hz > 0 && o.rate_hz <= 10000)) usage("--rate-hz must be in (0, 10000]");
  if (!(o.duration_s > 0)) usage("--duration must be > 0");
  if (!(o.script.ramp_s > 0)) usage("--ramp-s must be > 0");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ffteleop;
  const Options o = parse(argc, argv);
  try {
    rt::install_stop_signals();
    dds::Participant participant({o.domain, "", "", "ffteleop-standin-device", {}});
    dds::OperatorForceWriter writer(participant);
    // Publish only once a master listens, or the first samples go to nobody.
    if (!writer.wait_for_match(std::chrono::milliseconds(o.wait_for_master_ms))) {
      std::cerr << "ffteleop-standin-device: no master matched on domain " << o.domain << "\n";
      return 1;
    }
    std::ofstream log;
    std::vector<OperatorForceSample> sent;
    if (!o.log.empty()) sent.reserve(static_cast<std::size_t>(o.duration_s * o.rate_hz) + 16);

    OperatorForceSample s;
    s.device_id = o.device_id != 0 ? o.device_id : draw_stream_id();
    s.has_derivatives = o.derivatives;
    const auto period_ns = static_cast<std::int64_t>(1e9 / o.rate_hz);
    const auto samples = static_cast<std::int64_t>(o.duration_s * o.rate_hz);
    rt::PeriodicTimer timer(period_ns);
    const std::int64_t start_ns = rt::monotonic_ns();
    for (std::int64_t k = 0; k < samples && !rt::stop_requested(); ++k) {
      timer.wait();
      const double t = static_cast<double>(rt::monotonic_ns() - start_ns) * 1e-9;
      double f = 0, f_dot = 0, f_ddot = 0;
      o.script.at(t, f, f_dot, f_ddot);
      s.seq = static_cast<std::uint64_t>(k) + 1;
      s.stamp_ns = rt::realtime_ns();
      s.force_n = f;
      s.force_dot_nps = o.derivatives ? f_dot : 0.0;
      s.force_ddot_nps2 = o.derivatives ? f_ddot : 0.0;
      writer.write(s);
      if (!o.log.empty()) sent.push_back(s);
    }
    if (!o.log.empty()) {
      log.open(o.log);
      log << "seq,stamp_ns,force_n\n";
      log.precision(17);
      for (const OperatorForceSample& x : sent) {
        log << x.seq << "," << x.stamp_ns << "," << x.force_n << "\n";
      }
      if (!log) {
        std::cerr << "ffteleop-standin-device: cannot write " << o.log << "\n";
        return 1;
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "ffteleop-standin-device: " << e.what() << "\n";
    return 1;
  }
}
