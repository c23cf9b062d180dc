#include "common/core/link/tdpa.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

double tdpa_energy_to_burn(double budget_j, double output_j) {
  const double after = budget_j - output_j;  // W if the output passed unchanged
  if (after >= 0.0) return 0.0;
  return std::min(-after, output_j);
}

void TdpaMasterPort::after_receive(SlaveState& state, const PortTime&) {
  peer_.receive(state.stream_id, state.energy_in_j, energy_.out_j);
}

double tdpa_correct(double output, double outflow_j, double budget_j, double cap,
                    PortEnergy& energy) {
  const double burn_j = tdpa_energy_to_burn(budget_j, outflow_j);
  if (burn_j <= 0.0) return 0.0;
  // Slave: F −= α·ẋ with α = r/(dt·ẋ²); master: ẋ_m += β·Fh with
  // β = r/(dt·Fh²). Both are the output scaled by (1 − r/outflow).
  const double change = std::clamp(-output * (burn_j / outflow_j), -cap, cap);
  energy.dissipated_j += outflow_j * (-change / output);
  return change;
}

void TdpaMasterPort::display(OperatorPerception& seen, double effort_n, const PortTime& time) {
  const double dt = time.dt_s;
  double& flow = seen.velocity_mps;
  energy_.correction = 0.0;
  const double outflow_j = -effort_n * flow * dt;  // to the operator
  if (outflow_j > 0.0 && std::abs(effort_n) > p_.min_effort_n) {
    energy_.correction = tdpa_correct(flow, outflow_j, peer_.budget_j(energy_.out_j),
                                      p_.max_flow_correction_mps, energy_);
    flow += energy_.correction;
  }
  count_port_power(energy_, effort_n * flow, dt);
  energy_.observed_j = peer_.budget_j(energy_.out_j);
}

void TdpaMasterPort::before_send(ForceCommand& command, const PortTime&) {
  command.energy_in_j = energy_.in_j;
}

void TdpaSlavePort::after_receive(ForceCommand& command, const PortTime&) {
  peer_.receive(command.stream_id, command.energy_in_j, energy_.out_j);
}

void TdpaSlavePort::deliver(ForceCommand& command, const SlaveFlow& flow, const PortTime& time) {
  const double dt = time.dt_s;
  const double v = flow.velocity_mps;
  energy_.correction = 0.0;
  const double outflow_j = command.force_n * v * dt;  // into the slave
  if (outflow_j > 0.0 && std::abs(v) > p_.min_flow_mps) {
    energy_.correction = tdpa_correct(command.force_n, outflow_j, peer_.budget_j(energy_.out_j),
                                      p_.max_effort_correction_n, energy_);
    command.force_n += energy_.correction;
  }
  count_port_power(energy_, -command.force_n * v, dt);
  energy_.observed_j = peer_.budget_j(energy_.out_j);
}

void TdpaSlavePort::before_send(SlaveState& state, const PortTime&) {
  state.energy_in_j = energy_.in_j;
}

}  // namespace ffteleop
