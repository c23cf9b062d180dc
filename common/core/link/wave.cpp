#include "common/core/link/wave.hpp"

#include <cmath>
#include <numbers>

namespace ffteleop {

void WaveReceiver::receive(std::uint64_t stream_id, double wave, double sender_energy_j,
                           double dt_s) {
  // The sender counts this wave's ½w²·dt in the energy it reports with it
  // (both ends step with the scenario's dt).
  peer_.receive(stream_id, sender_energy_j, out_j_, 0.5 * wave * wave * dt_s);
  held_ = wave;
}

double WaveReceiver::output(double dt_s) {
  double w = held_;
  if (p_.filter_cutoff_hz > 0.0) {
    // First-order low-pass, exact discretization of ω/(s + ω) for a held
    // input; the coefficient is kept while dt stays the same.
    if (dt_s != filter_dt_s_) {
      filter_dt_s_ = dt_s;
      filter_gain_ = 1.0 - std::exp(-2.0 * std::numbers::pi * p_.filter_cutoff_hz * dt_s);
    }
    filtered_ += filter_gain_ * (held_ - filtered_);
    w = filtered_;
  }
  const double energy_j = 0.5 * w * w * dt_s;
  if (p_.guard == WaveGuard::kEnergy) {
    const double budget_j = peer_.budget_j(out_j_);
    if (energy_j > budget_j) {
      const double allowed_j = budget_j > 0.0 ? budget_j : 0.0;
      const double scaled = std::sqrt(2.0 * allowed_j / dt_s);
      guarded_j_ += energy_j - allowed_j;
      w = std::copysign(scaled, w);
      out_j_ += allowed_j;
      return w;
    }
  }
  out_j_ += energy_j;
  return w;
}

WaveMasterPort::WaveMasterPort(const WaveParams& params)
    : p_(params), sqrt_2b_(std::sqrt(2.0 * params.impedance_n_s_per_m)), returning_(params) {}

void WaveMasterPort::after_receive(SlaveState& state, const PortTime& time) {
  returning_.receive(state.stream_id, state.wave_sqrt_w, state.energy_in_j, time.dt_s);
}

void WaveMasterPort::display(OperatorPerception& seen, double effort_n, const PortTime& time) {
  const double b = p_.impedance_n_s_per_m;
  const double v = returning_.output(time.dt_s);
  const double flow = (effort_n - sqrt_2b_ * v) / b;
  seen.velocity_mps = flow;
  sent_wave_ = (effort_n + b * flow) / sqrt_2b_;  // = √(2/b)·Fh − v
  sent_energy_j_ += 0.5 * sent_wave_ * sent_wave_ * time.dt_s;
  // Power into the channel at this port, ½(u² − v²) = Fh·ẋ_m.
  count_port_power(energy_, effort_n * flow, time.dt_s);
  energy_.dissipated_j = returning_.guarded_j();
  energy_.observed_j = returning_.received_energy_j() - returning_.output_energy_j();
}

void WaveMasterPort::before_send(ForceCommand& command, const PortTime&) {
  command.wave_sqrt_w = sent_wave_;
  command.energy_in_j = sent_energy_j_;
}

WaveSlavePort::WaveSlavePort(const WaveParams& params)
    : p_(params), sqrt_2b_(std::sqrt(2.0 * params.impedance_n_s_per_m)), forward_(params) {}

void WaveSlavePort::after_receive(ForceCommand& command, const PortTime& time) {
  forward_.receive(command.stream_id, command.wave_sqrt_w, command.energy_in_j, time.dt_s);
}

void WaveSlavePort::channel_output(ForceCommand& command, const SlaveFlow& flow,
                                   const PortTime& time) {
  const double b = p_.impedance_n_s_per_m;
  wave_in_ = forward_.output(time.dt_s);
  command.force_n = sqrt_2b_ * wave_in_ - b * flow.velocity_mps;
  // The derivatives of F = √(2b)·u − b·ẋ for the exact command filter: the
  // master's u moves as √(2/b)·Fh between returning waves, so u̇ ≈ √(2/b)·Ḟh;
  // the slave's jerk is not known and is left out (docs/passivity.md).
  command.force_dot_nps = 2.0 * command.force_dot_nps - b * flow.acceleration_mps2;
  command.force_ddot_nps2 = 2.0 * command.force_ddot_nps2;
}

void WaveSlavePort::deliver(ForceCommand& command, const SlaveFlow& flow, const PortTime& time) {
  const double b = p_.impedance_n_s_per_m;
  sent_wave_ = (command.force_n - b * flow.velocity_mps) / sqrt_2b_;
  sent_energy_j_ += 0.5 * sent_wave_ * sent_wave_ * time.dt_s;
  count_port_power(energy_, -command.force_n * flow.velocity_mps, time.dt_s);
  energy_.dissipated_j = forward_.guarded_j();
  energy_.observed_j = forward_.received_energy_j() - forward_.output_energy_j();
}

void WaveSlavePort::before_send(SlaveState& state, const PortTime&) {
  state.wave_sqrt_w = sent_wave_;
  state.energy_in_j = sent_energy_j_;
}

}  // namespace ffteleop
