#include "lab/live/status_line.hpp"

#include <cstdio>

namespace ffteleop {

namespace {

std::string count_or_dash(const std::optional<std::uint64_t>& n) {
  return n ? std::to_string(*n) : std::string("-");
}

}  // namespace

std::string format_status_line(const StatusSnapshot& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.1f/%.1f s", s.elapsed_s, s.duration_s);
  std::string line = s.label + "  " + buf;
  if (!s.watching) return line;
  if (!s.slave_status) {
    line += "  waiting for the slave's state";
  } else {
    line += "  ";
    line += slave_status_name(*s.slave_status);
    std::snprintf(buf, sizeof buf, "  Fm %.2f N", s.measured_force_n);
    line += buf;
    if (s.round_trip_ms) {
      std::snprintf(buf, sizeof buf, "  rtt %.1f ms", *s.round_trip_ms);
      line += buf;
    }
    if (s.state_age_s > 1.5) {
      std::snprintf(buf, sizeof buf, "  (state %.1f s old)", s.state_age_s);
      line += buf;
    }
  }
  if (s.netem) {
    line += "  netem drops " + count_or_dash(s.netem_forward_drops) + "/" +
            count_or_dash(s.netem_backward_drops);
  }
  return line;
}

}  // namespace ffteleop
