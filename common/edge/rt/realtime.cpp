#include "common/edge/rt/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

namespace ffteleop::rt {

namespace {

std::int64_t clock_ns(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::atomic<int> g_stop_signal{0};

void on_stop_signal(int signal) { g_stop_signal.store(signal, std::memory_order_relaxed); }

// The CPUs of the process before apply_rt_options() first pinned a thread:
// what reset_thread_to_normal() gives back.
cpu_set_t g_unpinned_cpus;
std::atomic<bool> g_unpinned_known{false};

void remember_unpinned_cpus() {
  if (g_unpinned_known.load(std::memory_order_acquire)) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return;
  g_unpinned_cpus = set;
  g_unpinned_known.store(true, std::memory_order_release);
}

}  // namespace

std::int64_t realtime_ns() { return clock_ns(CLOCK_REALTIME); }
std::int64_t monotonic_ns() { return clock_ns(CLOCK_MONOTONIC); }

std::vector<std::string> apply_rt_options(const RtOptions& options) {
  std::vector<std::string> warnings;
  remember_unpinned_cpus();
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(options.cpu, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (err != 0) {
      warnings.push_back("cannot pin to CPU " + std::to_string(options.cpu) + " (" +
                         std::strerror(err) + ")");
    }
  }
  if (!options.enabled) return warnings;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warnings.push_back(std::string("mlockall failed (") + std::strerror(errno) +
                       "): pages may fault during the loop");
  }
  sched_param param{};
  param.sched_priority = options.priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (err != 0) {
    warnings.push_back("SCHED_FIFO priority " + std::to_string(options.priority) +
                       " not permitted (" + std::strerror(err) + "): running SCHED_OTHER");
  }
  return warnings;
}

bool reset_thread_to_normal() noexcept {
  sched_param param{};
  bool ok = pthread_setschedparam(pthread_self(), SCHED_OTHER, &param) == 0;
  if (g_unpinned_known.load(std::memory_order_acquire)) {
    ok =
        pthread_setaffinity_np(pthread_self(), sizeof g_unpinned_cpus, &g_unpinned_cpus) == 0 && ok;
  }
  return ok;
}

ThreadScheduling current_thread_scheduling() noexcept {
  ThreadScheduling s;
  sched_param param{};
  int policy = 0;
  if (pthread_getschedparam(pthread_self(), &policy, &param) == 0) {
    s.policy = policy;
    s.priority = param.sched_priority;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) == 0) s.cpu_count = CPU_COUNT(&set);
  return s;
}

PeriodicTimer::PeriodicTimer(std::int64_t period_ns)
    : period_ns_(period_ns), next_ns_(monotonic_ns() + period_ns) {}

int PeriodicTimer::wait() {
  timespec ts{};
  ts.tv_sec = next_ns_ / 1'000'000'000;
  ts.tv_nsec = next_ns_ % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (stop_requested()) break;
  }
  const std::int64_t now = monotonic_ns();
  int missed = 0;
  next_ns_ += period_ns_;
  if (now >= next_ns_) {
    missed = static_cast<int>((now - next_ns_) / period_ns_) + 1;
    next_ns_ = now + period_ns_;
  }
  return missed;
}

void install_stop_signals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool stop_requested() { return g_stop_signal.load(std::memory_order_relaxed) != 0; }
int stop_signal() { return g_stop_signal.load(std::memory_order_relaxed); }

}  // namespace ffteleop::rt
