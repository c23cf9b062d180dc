// The link-layer hooks between each end and its channel (docs/architecture.md,
// "Link layers"; docs/passivity.md): where a passivity layer (time-domain
// passivity, wave variables) sits. Seen as a two-port, the channel takes an
// effort in at the master (the operator force Fh) and gives a flow out (the
// velocity the operator is shown); at the slave it gives an effort out (the
// force command) and takes a flow in (the slave's velocity).
//
// The master's port sees every state it accepted just after it was received,
// the flow it displays once per tick, and every command just before it is
// sent; the slave's port sees every command it accepted just after it was
// received, the effort it delivers once per tick (before and after the safety
// supervisor's hold factor), and every state just before it is sent. Both
// ends hold their port, offline (Simulator) and live (the executables), so a
// layer runs the same code in both. Pure: no clocks, threads or I/O; the
// ends pass the time, and dt_s is the scenario's step, never a clock's.
#pragma once

#include <cstdint>

#include "common/core/model/operator_model.hpp"
#include "common/core/model/samples.hpp"

namespace ffteleop {

// When a hook is called: seconds since the end's first tick, and the tick period.
struct PortTime {
  double t_s = 0.0;
  double dt_s = 0.0;
};

// The slave's flow at a tick: its velocity now, and its last computed acceleration.
struct SlaveFlow {
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
};

// What a port has observed and done, cumulative since it started
// (docs/passivity.md, "Energy bookkeeping"). Zero for "none".
struct PortEnergy {
  double in_j = 0.0;          // energy this port put into the channel
  double out_j = 0.0;         // energy the channel gave out at this port (after the correction)
  double dissipated_j = 0.0;  // energy the port's passivity controller burnt
  double observed_j = 0.0;    // the observer's W after this tick's correction
  double correction = 0.0;    // this tick's correction (N at the slave, m/s at the master)
};

// Counts one tick's power into the channel at a port (P·dt into in_j when
// P ≥ 0, into out_j when P < 0).
inline void count_port_power(PortEnergy& energy, double power_into_channel_w, double dt_s) {
  if (power_into_channel_w >= 0.0) {
    energy.in_j += power_into_channel_w * dt_s;
  } else {
    energy.out_j -= power_into_channel_w * dt_s;
  }
}

// Master end: between the master (operator, master controller) and the channel.
class MasterPort {
 public:
  virtual ~MasterPort() = default;
  // A state the master's validator accepted, in arrival order, before the
  // master controller and the operator see it.
  virtual void after_receive(SlaveState& state, const PortTime& time) = 0;
  // Once per tick, after the operator source produced `effort_n` (Fh) on the
  // held perception: the flow the channel shows the operator this tick. The
  // port may change `seen` (velocity: the channel's flow output); the
  // operator source is stepped on what it leaves.
  virtual void display(OperatorPerception& seen, double effort_n, const PortTime& time) = 0;
  // The command about to be sent; may change it (it is sent as changed).
  virtual void before_send(ForceCommand& command, const PortTime& time) = 0;
  virtual PortEnergy energy() const { return {}; }
};

// Slave end: between the channel and the slave (safety supervisor, controller).
class SlavePort {
 public:
  virtual ~SlavePort() = default;
  // A command the slave's validator accepted, in arrival order.
  virtual void after_receive(ForceCommand& command, const PortTime& time) = 0;
  // Once per tick, before the safety supervisor's hold factor: the channel's
  // effort output, from the newest accepted command (held between commands).
  virtual void channel_output(ForceCommand& command, const SlaveFlow& flow,
                              const PortTime& time) = 0;
  // Once per tick, after the hold factor: the effort the controller gets.
  // The port may change it (a passivity controller's correction); this is
  // the effort that enters the slave, so the port's energy is counted here.
  virtual void deliver(ForceCommand& command, const SlaveFlow& flow, const PortTime& time) = 0;
  // The state about to be sent; may change it (it is sent and recorded as changed).
  virtual void before_send(SlaveState& state, const PortTime& time) = 0;
  virtual PortEnergy energy() const { return {}; }
};

// "none": samples pass unchanged.
class PassthroughMasterPort final : public MasterPort {
 public:
  void after_receive(SlaveState&, const PortTime&) override {}
  void display(OperatorPerception&, double, const PortTime&) override {}
  void before_send(ForceCommand&, const PortTime&) override {}
};

class PassthroughSlavePort final : public SlavePort {
 public:
  void after_receive(ForceCommand&, const PortTime&) override {}
  void channel_output(ForceCommand&, const SlaveFlow&, const PortTime&) override {}
  void deliver(ForceCommand&, const SlaveFlow&, const PortTime&) override {}
  void before_send(SlaveState&, const PortTime&) override {}
};

}  // namespace ffteleop
