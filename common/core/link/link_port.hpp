// The link-layer hooks between each end and its channel (docs/architecture.md,
// "Link layers"): where a passivity layer (time-domain passivity, wave
// variables) sits. The master's port sees every command just before it is
// sent and every state it accepted just after it was received; the slave's
// port sees every command it accepted just after it was received and every
// state just before it is sent. Both ends hold their port, offline
// (Simulator) and live (the executables), so a layer runs the same code in
// both. Pure: no clocks, threads or I/O; the ends pass the time.
#pragma once

#include <cstdint>

#include "common/core/model/samples.hpp"

namespace ffteleop {

// When a hook is called: seconds since the end's first tick, and the tick period.
struct PortTime {
  double t_s = 0.0;
  double dt_s = 0.0;
};

// Master end: between the master (operator, master controller) and the channel.
class MasterPort {
 public:
  virtual ~MasterPort() = default;
  // The command about to be sent; may change it (it is sent as changed).
  virtual void before_send(ForceCommand& command, const PortTime& time) = 0;
  // A state the master's validator accepted, in arrival order, before the
  // master controller and the operator see it.
  virtual void after_receive(SlaveState& state, const PortTime& time) = 0;
};

// Slave end: between the channel and the slave (safety supervisor, controller).
class SlavePort {
 public:
  virtual ~SlavePort() = default;
  // A command the slave's validator accepted, in arrival order, before the
  // safety supervisor scales it and the controller applies it.
  virtual void after_receive(ForceCommand& command, const PortTime& time) = 0;
  // The state about to be sent; may change it (it is sent and recorded as changed).
  virtual void before_send(SlaveState& state, const PortTime& time) = 0;
};

// "none": samples pass unchanged.
class PassthroughMasterPort final : public MasterPort {
 public:
  void before_send(ForceCommand&, const PortTime&) override {}
  void after_receive(SlaveState&, const PortTime&) override {}
};

class PassthroughSlavePort final : public SlavePort {
 public:
  void after_receive(ForceCommand&, const PortTime&) override {}
  void before_send(SlaveState&, const PortTime&) override {}
};

}  // namespace ffteleop
