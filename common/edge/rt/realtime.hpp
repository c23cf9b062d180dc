// Real-time edges for the 1 kHz loops: clocks, absolute-time periodic sleep,
// SCHED_FIFO / mlockall / CPU pinning with graceful fallback, stop signals.
// docs/realtime.md says which thread gets what.
#pragma once

#include <cstdint>
#include <ctime>
#include <string>
#include <vector>

namespace ffteleop::rt {

std::int64_t realtime_ns();   // CLOCK_REALTIME: the stamps on the wire (docs/interfaces.md)
std::int64_t monotonic_ns();  // CLOCK_MONOTONIC: scheduling

struct RtOptions {
  bool enabled = false;  // --rt: SCHED_FIFO + mlockall
  int priority = 80;     // SCHED_FIFO priority
  int cpu = -1;          // pin to this CPU (with or without --rt); -1: no pinning
  // With --rt: SCHED_FIFO priority, on every CPU, for the threads made before
  // the loop turns real-time (Fast DDS's receive and event threads); 0: they
  // keep normal scheduling; kAutoDdsPriority: `priority` - 10. Below
  // `priority`, so they never delay the loop, and above every SCHED_OTHER
  // thread: the loop takes samples under the reader's lock, so a DDS thread
  // starved by normal load would stall the loop behind it (priority
  // inversion, measured in docs/realtime.md, "Transport").
  static constexpr int kAutoDdsPriority = -1;
  int dds_priority = kAutoDdsPriority;

  // The DDS threads' SCHED_FIFO priority these options give (0: normal).
  int effective_dds_priority() const {
    if (!enabled) return 0;
    if (dds_priority == kAutoDdsPriority)
      return priority > 11 ? priority - 10 : (priority > 1 ? 1 : 0);
    return dds_priority;
  }
  // Empty, or why `dds_priority` cannot be used with `priority`.
  std::string dds_priority_error() const {
    if (dds_priority == kAutoDdsPriority || dds_priority == 0) return {};
    if (dds_priority < 0 || dds_priority >= priority) {
      return "--rt-dds-priority must be 0 (normal scheduling), or 1 to " +
             std::to_string(priority - 1) + " (below --rt-priority " + std::to_string(priority) +
             "); default --rt-priority - 10";
    }
    return {};
  }
};

// Applies what it can; returns one warning per thing not permitted (never throws).
// The CPU pin and SCHED_FIFO apply to the CALLING THREAD only; mlockall (with
// `enabled`) to the whole process. Threads the caller creates afterwards
// inherit the pin and the policy, so call it on the loop thread once every
// other thread (DDS, recorder, notices) exists: live::LoopProgram does.
std::vector<std::string> apply_rt_options(const RtOptions& options);

// For a thread started from an already real-time thread: back to SCHED_OTHER
// and to the CPUs the process had before any pin (never throws; false if the
// kernel refused either).
bool reset_thread_to_normal() noexcept;

// The calling thread's scheduling, as the kernel reports it (for tests and
// diagnostics).
struct ThreadScheduling {
  int policy = 0;     // SCHED_OTHER, SCHED_FIFO, ...
  int priority = 0;   // SCHED_FIFO/RR priority, 0 otherwise
  int cpu_count = 0;  // CPUs the thread may run on
};
ThreadScheduling current_thread_scheduling() noexcept;

// Wakes at start + k·period on CLOCK_MONOTONIC (absolute time, so the period
// does not drift with the work done in it).
class PeriodicTimer {
 public:
  explicit PeriodicTimer(std::int64_t period_ns);
  // Sleeps until the next tick; returns how many ticks were missed (0 normally).
  // After an overrun longer than a period it re-anchors instead of bursting.
  int wait();
  std::int64_t period_ns() const { return period_ns_; }
  // The scheduled time of the current tick (CLOCK_MONOTONIC).
  std::int64_t tick_ns() const { return next_ns_ - period_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_;
};

// SIGINT/SIGTERM set a flag the loops poll; the handler does nothing else.
void install_stop_signals();
bool stop_requested();
int stop_signal();  // the signal received, 0 if none

}  // namespace ffteleop::rt
