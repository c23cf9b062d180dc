#include "lab/sweep/progress.hpp"

#include <cmath>
#include <cstdio>

namespace ffteleop {

double eta_s(const Progress& p) {
  const std::size_t ran = p.done > p.skipped ? p.done - p.skipped : 0;
  if (ran == 0) return p.done >= p.total ? 0.0 : -1.0;
  return p.elapsed_s / static_cast<double>(ran) * static_cast<double>(p.total - p.done);
}

std::string format_duration(double seconds) {
  if (seconds < 0 || !std::isfinite(seconds)) return "?";
  const long total = std::lround(seconds);
  char buf[32];
  if (total >= 3600) {
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", total / 3600, total / 60 % 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ld:%02ld", total / 60, total % 60);
  }
  return buf;
}

namespace {
int percent(const Progress& p) {
  return p.total == 0 ? 100 : static_cast<int>(100 * p.done / p.total);
}
}  // namespace

std::string progress_bar(const Progress& p, int width) {
  const int filled = p.total == 0 ? width : static_cast<int>(width * p.done / p.total);
  std::string bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
  char buf[128];
  std::snprintf(buf, sizeof buf, " %zu/%zu %3d%%  %s elapsed  ETA %s", p.done, p.total, percent(p),
                format_duration(p.elapsed_s).c_str(), format_duration(eta_s(p)).c_str());
  return bar + buf;
}

std::string progress_line(const std::string& what, const Progress& p) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: %zu/%zu points (%d%%), %s elapsed, ETA %s", what.c_str(),
                p.done, p.total, percent(p), format_duration(p.elapsed_s).c_str(),
                format_duration(eta_s(p)).c_str());
  return buf;
}

}  // namespace ffteleop
