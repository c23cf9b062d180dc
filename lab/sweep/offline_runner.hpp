// Running offline sweep points on every core: the one runner that
// `ffteleop sweep` and `ffteleop tune` share, so that a point's result is the
// same whichever command asked for it (docs/sweeps.md).
#pragma once

#include <functional>
#include <vector>

#include "common/core/sim/simulator.hpp"
#include "lab/sweep/experiment.hpp"
#include "lab/sweep/sweep_results.hpp"

namespace ffteleop {

// One point through the offline Simulator; wall_time_s is its own run time.
SweepOutcome run_offline_point(const SweepPoint& point, double divergence_speed_mps,
                               const SimulatorOptions& options);

struct OfflineRunHooks {
  // Called on the calling thread for each finished point, in completion
  // order (not point order). May throw: the run stops and rethrows.
  std::function<void(const SweepPoint&, const SweepOutcome&)> on_done;
  // Called on the calling thread at least every 200 ms (progress redraws).
  std::function<void()> on_tick;
};

// `jobs` threads take `pending` in order. Returns false if interrupted
// (rt::stop_requested(): SIGINT/SIGTERM), after the running points finished
// and were handed to on_done. A point that throws stops the run; its
// exception is rethrown once the workers have stopped.
bool run_offline_points(const std::vector<const SweepPoint*>& pending, double divergence_speed_mps,
                        const SimulatorOptions& options, unsigned jobs,
                        const OfflineRunHooks& hooks);

}  // namespace ffteleop
