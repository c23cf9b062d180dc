#include "lab/sweep/offline_runner.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "common/edge/rt/realtime.hpp"
#include "lab/live/link_impairments.hpp"

namespace ffteleop {

SweepOutcome run_offline_point(const SweepPoint& p, double divergence_speed_mps,
                               const SimulatorOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Simulator simulator(p.scenario, p.controller, offline_links(p.scenario, p.link), options);
  SweepOutcome o;
  o.metrics = simulator.run().metrics;
  o.diverged = is_diverged(o.metrics, divergence_speed_mps);
  o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

bool run_offline_points(const std::vector<const SweepPoint*>& pending, double divergence_speed_mps,
                        const SimulatorOptions& options, unsigned jobs,
                        const OfflineRunHooks& hooks) {
  struct Done {
    const SweepPoint* point;
    SweepOutcome outcome;
  };
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<Done> done;
  std::exception_ptr failure;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  unsigned running = jobs;
  std::vector<std::thread> workers;
  for (unsigned w = 0; w < jobs; ++w) {
    workers.emplace_back([&] {
      for (;;) {
        if (stop.load() || rt::stop_requested()) break;
        const std::size_t i = next.fetch_add(1);
        if (i >= pending.size()) break;
        try {
          SweepOutcome outcome = run_offline_point(*pending[i], divergence_speed_mps, options);
          const std::lock_guard lock(mutex);
          done.push_back({pending[i], std::move(outcome)});
        } catch (...) {
          const std::lock_guard lock(mutex);
          if (!failure) failure = std::current_exception();
          stop = true;
        }
        cv.notify_one();
      }
      const std::lock_guard lock(mutex);
      --running;
      cv.notify_one();
    });
  }
  std::exception_ptr hook_failure;
  for (;;) {
    std::deque<Done> batch;
    bool all_stopped;
    {
      std::unique_lock lock(mutex);
      cv.wait_for(lock, std::chrono::milliseconds(200),
                  [&] { return !done.empty() || running == 0; });
      batch.swap(done);
      all_stopped = running == 0;
    }
    for (const Done& d : batch) {
      if (hook_failure) break;
      try {
        if (hooks.on_done) hooks.on_done(*d.point, d.outcome);
      } catch (...) {
        hook_failure = std::current_exception();
        stop = true;
      }
    }
    if (hooks.on_tick) hooks.on_tick();
    if (all_stopped) break;
  }
  for (std::thread& t : workers) t.join();
  if (failure) std::rethrow_exception(failure);
  if (hook_failure) std::rethrow_exception(hook_failure);
  return next.load() >= pending.size() && !rt::stop_requested();
}

}  // namespace ffteleop
