// Google Benchmark: one simulation step, and whole 60 s paper runs.
// Targets: a tuning-function step ≤ 1 µs; the paper's three runs ≤ 150 ms together.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/model/operator_model.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/core/sim/slave_system.hpp"

namespace ffteleop {
namespace {

// The machines are shared and noisy: the fastest repetition is the best
// estimate of what the code costs, so report it beside mean and median.
double fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

// One control step as the simulator does it: slave output, RK4 of controller +
// plant + command filter, RK4 of the operator. Driven along the paper scenario's
// first seconds (in the tissue), with the command the operator produces.
void BM_TuningStep(benchmark::State& state) {
  const Scenario scenario;
  SlaveSystem slave(scenario, make_controller("tuning", scenario));
  const OperatorModel op(scenario.operator_model);
  OperatorState op_state = op.initial_state();
  const double dt = scenario.simulation.step_s;
  std::int64_t k = 0;
  for (auto _ : state) {
    if (++k % 5000 == 0) {  // stay in the tissue: restart every 5 s of virtual time
      state.PauseTiming();
      slave.reset();
      op_state = op.initial_state();
      state.ResumeTiming();
    }
    const OperatorOutput o = op.output(op_state, {0.0, 0.0, 0.0});
    ForceCommand command;
    command.force_n = o.force_n;
    command.force_dot_nps = o.force_dot_nps;
    const SlaveOutput out = slave.output(command);
    benchmark::DoNotOptimize(out);
    slave.step(command, dt);
    op.step(op_state, {out.position_m, out.velocity_mps, out.acceleration_mps2}, dt);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TuningStep)->ComputeStatistics("min", fastest);

void BM_PaperRun(benchmark::State& state) {
  const std::string kind(controller_registry().entries()[state.range(0)].name);
  state.SetLabel(kind);
  const Scenario scenario;
  for (auto _ : state) {
    SimulationResult r = Simulator(scenario, kind).run();
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_PaperRun)
    ->DenseRange(0, static_cast<int>(controller_registry().entries().size()) - 1)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest);

// The paper's three runs back to back, the figure the target is stated for.
void BM_PaperRunAllThree(benchmark::State& state) {
  const Scenario scenario;
  for (auto _ : state) {
    for (const char* kind : {"direct", "backstepping", "tuning"}) {
      SimulationResult r = Simulator(scenario, kind).run();
      benchmark::DoNotOptimize(r);
    }
  }
}
BENCHMARK(BM_PaperRunAllThree)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", fastest);

}  // namespace
}  // namespace ffteleop

BENCHMARK_MAIN();
