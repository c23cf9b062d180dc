#include "common/core/sim/simulator.hpp"

#include <cmath>

#include "common/core/control/controller_registry.hpp"

namespace ffteleop {

std::int64_t seconds_to_ns(double seconds) { return std::llround(seconds * 1e9); }

std::int64_t step_ns(const Scenario& scenario) { return seconds_to_ns(scenario.simulation.step_s); }

SimulationLinks constant_delay_links(const Scenario& scenario) {
  const std::int64_t period = step_ns(scenario);
  SimulationLinks links;
  links.forward = std::make_unique<ConstantDelayChannel<ForceCommand>>(
      seconds_to_ns(scenario.link.forward_delay_s), period);
  links.backward = std::make_unique<ConstantDelayChannel<SlaveState>>(
      seconds_to_ns(scenario.link.backward_delay_s), period);
  return links;
}

Simulator::Simulator(const Scenario& scenario, std::string controller, SimulationLinks links)
    : scenario_(scenario), controller_(std::move(controller)), links_(std::move(links)) {
  controller_registry().at(controller_);  // an unknown name fails here, not in run()
}

SimulationResult Simulator::run(TraceObserver* observer) {
  const OperatorModel operator_model(scenario_.operator_model);
  SlaveSystem slave(scenario_, make_controller(controller_, scenario_));
  MetricsAccumulator metrics(MetricsConfig::from_scenario(scenario_));

  const std::int64_t dt_ns = step_ns(scenario_);
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  const std::int64_t steps = std::llround(scenario_.simulation.duration_s / dt_s);

  OperatorState operator_state = operator_model.initial_state();
  OperatorPerception seen{scenario_.plant.initial_position_m, scenario_.plant.initial_velocity_mps,
                          0.0};
  ForceCommand applied;  // zero force until the first command arrives
  std::uint64_t command_seq = 0;
  std::uint64_t state_seq = 0;

  SimulationResult result;
  result.controller = controller_;
  if (observer != nullptr) observer->on_start(slave.diagnostic_specs());
  std::int64_t k = 0;
  for (; k <= steps; ++k) {
    const std::int64_t now_ns = k * dt_ns;

    // Master: perceive, latch phase, command, integrate the operator.
    if (auto state = links_.backward->receive(now_ns)) {
      seen = {state->position_m, state->velocity_mps, state->acceleration_mps2};
    }
    operator_model.update_phase(operator_state, seen);
    const OperatorOutput op = operator_model.output(operator_state, seen);
    ForceCommand command;
    command.seq = ++command_seq;
    command.stamp_ns = now_ns;
    command.force_n = op.force_n;
    command.force_dot_nps = op.force_dot_nps;
    command.force_ddot_nps2 = op.force_ddot_nps2;
    command.phase = op.phase;
    links_.forward->send(now_ns, command);

    // Slave: newest command, publish state, record, step.
    if (auto received = links_.forward->receive(now_ns)) applied = *received;
    const SlaveOutput out = slave.output(applied);
    SlaveState state;
    state.seq = ++state_seq;
    state.stamp_ns = now_ns;
    state.command_seq = applied.seq;
    state.command_stamp_ns = applied.stamp_ns;
    state.position_m = out.position_m;
    state.velocity_mps = out.velocity_mps;
    state.acceleration_mps2 = out.acceleration_mps2;
    state.measured_force_n = out.measured_force_n;
    state.control_force_n = out.control_force_n;
    state.desired_force_n = out.desired.force_n;
    links_.backward->send(now_ns, state);

    const double t_s = static_cast<double>(now_ns) * 1e-9;
    metrics.add({t_s, out.position_m, out.velocity_mps, out.measured_force_n, out.control_force_n,
                 out.control_force_dot_nps});
    if (observer != nullptr) {
      observer->on_row({t_s, out, applied, op, slave.diagnostics(applied)});
    }
    if (!slave.is_finite()) break;
    if (k == steps) break;  // the last row is recorded, not integrated past
    slave.step(applied, dt_s);
    operator_model.step(operator_state, seen, dt_s);
  }
  result.steps = k;
  result.metrics = metrics.result();
  return result;
}

}  // namespace ffteleop
