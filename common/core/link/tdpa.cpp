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

void TdpaMasterPort::display(OperatorPerception& seen, double effort_n, const PortTime& time) {
  const double dt = time.dt_s;
  double& flow = seen.velocity_mps;
  energy_.correction = 0.0;
  const double power_w = effort_n * flow;  // into the channel
  if (power_w < 0.0 && std::abs(effort_n) > p_.min_effort_n) {
    const double burn_j = tdpa_energy_to_burn(peer_.budget_j(energy_.out_j), -power_w * dt);
    if (burn_j > 0.0) {
      // v_m += β·Fh with β = r/(dt·Fh²): the outflow drops by exactly r.
      double correction = burn_j / (dt * effort_n);
      const double cap = p_.max_flow_correction_mps;
      correction = std::clamp(correction, -cap, cap);
      flow += correction;
      energy_.correction = correction;
      energy_.dissipated_j += correction * effort_n * dt;
    }
  }
  const double corrected_w = effort_n * flow;
  if (corrected_w >= 0.0) {
    energy_.in_j += corrected_w * dt;
  } else {
    energy_.out_j -= corrected_w * dt;
  }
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
  const double out_w = command.force_n * v;  // out of the channel, into the slave
  if (out_w > 0.0 && std::abs(v) > p_.min_flow_mps) {
    const double burn_j = tdpa_energy_to_burn(peer_.budget_j(energy_.out_j), out_w * dt);
    if (burn_j > 0.0) {
      // F −= α·ẋ with α = r/(dt·ẋ²): the outflow drops by exactly r.
      double correction = -burn_j / (dt * v);
      const double cap = p_.max_effort_correction_n;
      correction = std::clamp(correction, -cap, cap);
      command.force_n += correction;
      energy_.correction = correction;
      energy_.dissipated_j -= correction * v * dt;
    }
  }
  const double corrected_w = command.force_n * v;
  if (corrected_w >= 0.0) {
    energy_.out_j += corrected_w * dt;
  } else {
    energy_.in_j -= corrected_w * dt;
  }
  energy_.observed_j = peer_.budget_j(energy_.out_j);
}

void TdpaSlavePort::before_send(SlaveState& state, const PortTime&) {
  state.energy_in_j = energy_.in_j;
}

}  // namespace ffteleop
