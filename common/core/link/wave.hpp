// Wave variables (docs/passivity.md, "Wave variables"; Niemeyer & Slotine
// 1991, 2004). With wave impedance b > 0, effort F and flow ẋ at a port:
//   u = (F + b·ẋ)/√(2b)   the wave travelling master → slave
//   v = (F − b·ẋ)/√(2b)   the wave travelling slave → master
// The master knows its effort Fh and receives v: it shows the operator
//   ẋ_m = (Fh − √(2b)·v)/b and sends u = √(2/b)·Fh − v.
// The slave knows its flow ẋ and receives u: it delivers
//   F = √(2b)·u − b·ẋ and sends v = (F_applied − b·ẋ)/√(2b),
// F_applied being the effort after the safety supervisor's hold factor, so
// the wave sent always describes the power pair that entered the slave.
// Power into the channel is ½(u² − v²) at the master and ½(v² − u²) at the
// slave; with a constant delay the channel stores ½∫(u² + v²) ≥ 0.
//
// Received waves are held between samples and optionally low-passed (first
// order, `filter_cutoff_hz`; |H| ≤ 1, so the filter takes energy out, never
// in). Holding a wave over a gap, or a late sample repeated, puts out wave
// energy the sender never put in. With the energy guard (default) each
// receiver keeps its output wave's energy ½∫w² dt within the energy the
// sender reports (energy_in_j, the sender's ½∫w² dt, kept monotonic as
// TDPA's): past the budget the wave is scaled down to what is left.
#pragma once

#include "common/core/link/link_port.hpp"
#include "common/core/link/peer_energy.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// One direction's receiving end: hold, filter, guard (docs/passivity.md).
class WaveReceiver {
 public:
  explicit WaveReceiver(const WaveParams& params) : p_(params) {}

  void receive(std::uint64_t stream_id, double wave, double sender_energy_j, double dt_s);
  // The wave put out this tick (held, filtered, guarded); counts its energy.
  double output(double dt_s);

  double received_energy_j() const { return peer_.peer_in_j(); }
  double output_energy_j() const { return out_j_; }
  double guarded_j() const { return guarded_j_; }  // energy the guard withheld

 private:
  WaveParams p_;
  PeerEnergy peer_;
  double held_ = 0.0;
  double filtered_ = 0.0;
  double filter_dt_s_ = 0.0;
  double filter_gain_ = 0.0;
  double out_j_ = 0.0;
  double guarded_j_ = 0.0;
};

class WaveMasterPort final : public MasterPort {
 public:
  explicit WaveMasterPort(const WaveParams& params);

  void after_receive(SlaveState& state, const PortTime& time) override;
  void display(OperatorPerception& seen, double effort_n, const PortTime& time) override;
  void before_send(ForceCommand& command, const PortTime& time) override;
  PortEnergy energy() const override { return energy_; }
  // ½∫u² dt sent, and ½∫v² dt put out from the received waves.
  double sent_wave_energy_j() const { return sent_energy_j_; }
  double received_wave_energy_out_j() const { return returning_.output_energy_j(); }

 private:
  WaveParams p_;
  double sqrt_2b_;
  WaveReceiver returning_;
  double sent_wave_ = 0.0;
  double sent_energy_j_ = 0.0;
  PortEnergy energy_;
};

class WaveSlavePort final : public SlavePort {
 public:
  explicit WaveSlavePort(const WaveParams& params);

  void after_receive(ForceCommand& command, const PortTime& time) override;
  void channel_output(ForceCommand& command, const SlaveFlow& flow, const PortTime& time) override;
  void deliver(ForceCommand& command, const SlaveFlow& flow, const PortTime& time) override;
  void before_send(SlaveState& state, const PortTime& time) override;
  PortEnergy energy() const override { return energy_; }
  // ½∫v² dt sent, and ½∫u² dt put out from the received waves.
  double sent_wave_energy_j() const { return sent_energy_j_; }
  double received_wave_energy_out_j() const { return forward_.output_energy_j(); }

 private:
  WaveParams p_;
  double sqrt_2b_;
  WaveReceiver forward_;
  double wave_in_ = 0.0;  // this tick's u, as put out by the receiver
  double sent_wave_ = 0.0;
  double sent_energy_j_ = 0.0;
  PortEnergy energy_;
};

}  // namespace ffteleop
