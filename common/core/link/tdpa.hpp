// Time-domain passivity (docs/passivity.md, "TDPA"; Hannaford & Ryu 2002,
// Ryu, Preusche & Hirzinger; Artigas et al. for delayed channels): a
// passivity observer and a passivity controller at each port of the channel.
//
// Power is positive into the channel. Master port: P = Fh·v_m (Fh the
// operator's effort in, v_m the flow displayed to the operator); slave port:
// P = −F·ẋ (F the effort delivered, ẋ the slave's flow). Each port counts its
// input and output energy separately, sends its cumulative input with its
// samples (ForceCommand/SlaveState::energy_in_j) and keeps the largest it has
// heard from the other side (PeerEnergy). The observer, per tick,
//   W = E_in(peer, as heard) − E_out(here, after correction)
// must stay ≥ 0. When this tick's output would make it negative the
// controller burns exactly the excess, −W, and never more than the output
// itself (it can stop the outflow, not reverse it):
//   slave, impedance type (the channel outputs an effort):
//     F ← F − α·ẋ,  α = r / (dt·ẋ²)
//   master, admittance type (the channel outputs a flow):
//     v_m ← v_m + β·Fh,  β = r / (dt·Fh²)
// with r = min(−W, this tick's output energy), then the caps. The dissipated
// counter grows by r (the energy actually burnt).
#pragma once

#include "common/core/link/link_port.hpp"
#include "common/core/link/peer_energy.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// The energy to burn this tick at one port (docs/passivity.md, "TDPA"):
// `budget_j` is W before this tick, `output_j` > 0 this tick's output energy
// as offered. Returns r in [0, output_j].
double tdpa_energy_to_burn(double budget_j, double output_j);

// One port's passivity controller acting on its output variable (the
// effort at the slave, the flow at the master): the output is `output`, its
// outflow this tick `outflow_j` > 0 (linear in the output, so scaling the
// output by (1 − r/outflow_j) takes out exactly r), `cap` bounds |change|.
// Returns the change to add, and counts the energy burnt into `energy`.
double tdpa_correct(double output, double outflow_j, double budget_j, double cap,
                    PortEnergy& energy);

class TdpaMasterPort final : public MasterPort {
 public:
  explicit TdpaMasterPort(const TdpaParams& params) : p_(params) {}

  void after_receive(SlaveState& state, const PortTime& time) override;
  void display(OperatorPerception& seen, double effort_n, const PortTime& time) override;
  void before_send(ForceCommand& command, const PortTime& time) override;
  PortEnergy energy() const override { return energy_; }

 private:
  TdpaParams p_;
  PeerEnergy peer_;
  PortEnergy energy_;
};

class TdpaSlavePort final : public SlavePort {
 public:
  explicit TdpaSlavePort(const TdpaParams& params) : p_(params) {}

  void after_receive(ForceCommand& command, const PortTime& time) override;
  void channel_output(ForceCommand&, const SlaveFlow&, const PortTime&) override {}
  void deliver(ForceCommand& command, const SlaveFlow& flow, const PortTime& time) override;
  void before_send(SlaveState& state, const PortTime& time) override;
  PortEnergy energy() const override { return energy_; }

 private:
  TdpaParams p_;
  PeerEnergy peer_;
  PortEnergy energy_;
};

}  // namespace ffteleop
