// The live status line's watcher (docs/view.md "Status line"): a DDS reader of
// its own on the master-side domain, on a thread of its own, that redraws one
// line on a terminal every second while a live run lasts. A reader only: it
// never writes to DDS and never touches the run's child processes, so the
// experiment is the same with or without it (like ffteleop-view).
#pragma once

#include <cstdio>
#include <memory>
#include <string>

namespace ffteleop {

struct RunStatusSettings {
  std::string label;        // the line's first word (the controller, a sweep point's key)
  double duration_s = 0.0;  // the scenario's
  int master_domain = 0;
  bool netem = false;  // ffteleop-netem sits between master and slave
  // DDS Security material of the run; the watcher then joins with the `view`
  // identity in it, and without one shows the elapsed time only (and says why
  // once).
  std::string secure_dir;
};

class RunStatus {
 public:
  // Starts the watcher; the elapsed time counts from here. `out` is a
  // terminal (the caller checks): the line is redrawn after '\r'.
  RunStatus(const RunStatusSettings& settings, std::FILE* out);
  // Stops the thread and ends the line (the last state stays on screen).
  ~RunStatus();
  RunStatus(const RunStatus&) = delete;
  RunStatus& operator=(const RunStatus&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffteleop
