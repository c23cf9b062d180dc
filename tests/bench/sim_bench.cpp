// Google Benchmark: one simulation step, and whole 60 s paper runs.
// Targets (docs/performance.md, 0.9.0): a tuning-function step ≤ 0.8 µs (it
// was ≤ 1 µs); the paper's three runs ≤ 150 ms together; a passivity layer's
// port work ≤ 5 % of a step. tests/bench/speed_compare.sh runs two builds'
// sim_bench side by side, with the sweep and `ffteleop sim` process figures.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/link/link_layers.hpp"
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

const char* const kLayers[] = {"none", "tdpa", "wave"};

// One tick of a passivity layer's two ports, every hook as the sites call
// it (docs/passivity.md): the master receives a state, displays a flow and
// sends a command; the slave receives it, outputs and delivers an effort and
// sends a state. The samples carry moving values so that the correction
// branches are taken.
void BM_LayerPortsTick(benchmark::State& state) {
  Scenario scenario;
  scenario.passivity.method = kLayers[state.range(0)];
  state.SetLabel(scenario.passivity.method);
  std::unique_ptr<MasterPort> master = make_master_port(scenario);
  std::unique_ptr<SlavePort> slave = make_slave_port(scenario);
  const double dt = scenario.simulation.step_s;
  SlaveState slave_state;
  slave_state.stream_id = 2;
  ForceCommand command;
  command.stream_id = 1;
  std::int64_t k = 0;
  for (auto _ : state) {
    const double phase = 0.001 * static_cast<double>(++k % 4096);
    const PortTime time{dt * static_cast<double>(k), dt};
    master->after_receive(slave_state, time);
    OperatorPerception seen{0.001, 0.001 * std::sin(7.0 * phase), 0.0};
    master->display(seen, 0.004 * std::cos(5.0 * phase), time);
    command.force_n = 0.004 * std::cos(5.0 * phase);
    master->before_send(command, time);
    slave->after_receive(command, time);
    const SlaveFlow flow{0.001 * std::sin(3.0 * phase), 0.0};
    ForceCommand applied = command;
    slave->channel_output(applied, flow, time);
    slave->deliver(applied, flow, time);
    slave->before_send(slave_state, time);
    benchmark::DoNotOptimize(applied);
    benchmark::DoNotOptimize(seen);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LayerPortsTick)->DenseRange(0, 2)->ComputeStatistics("min", fastest);

// The 60 s paper run with each layer, side by side with none.
void BM_PaperRunWithLayer(benchmark::State& state) {
  const std::string controller = state.range(0) == 0 ? "direct" : "tuning";
  Scenario scenario;
  scenario.passivity.method = kLayers[state.range(1)];
  state.SetLabel(controller + "/" + scenario.passivity.method);
  for (auto _ : state) {
    SimulationResult r = Simulator(scenario, controller).run();
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_PaperRunWithLayer)
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest);

}  // namespace
}  // namespace ffteleop

BENCHMARK_MAIN();
