// Progress of a long job (a sweep) as text: a bar with ETA for a terminal,
// plain lines for logs and CI. Pure formatting, tested without a clock.
#pragma once

#include <cstddef>
#include <string>

namespace ffteleop {

struct Progress {
  std::size_t done = 0;  // finished so far, skipped ones included
  std::size_t total = 0;
  std::size_t skipped = 0;  // reused from an earlier run (no time spent)
  double elapsed_s = 0.0;   // since this run started
};

// Seconds left at this run's pace (points run, not skipped); negative if
// nothing has run yet.
double eta_s(const Progress& p);

// "h:mm:ss" or "m:ss"; "?" for a negative time.
std::string format_duration(double seconds);

// "[#########...........]  45/153  29%  0:04 elapsed  ETA 0:10" of `width`
// bar characters, for redrawing in place after '\r'.
std::string progress_bar(const Progress& p, int width);

// "sweep: 45/153 points (29%), 0:04 elapsed, ETA 0:10".
std::string progress_line(const std::string& what, const Progress& p);

}  // namespace ffteleop
