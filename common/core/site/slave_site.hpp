// One tick of the slave end (docs/reliability.md, "What the slave accepts",
// "Safe hold", "FAULT"): the received commands are validated (every sample
// gets a verdict), the accepted ones pass the link port, the safety
// supervisor decides the hold factor, the SlaveSystem's output is computed on
// the scaled command, a non-finite output or state puts the slave in FAULT
// (zero command, the last finite output reported, never stepped again), and
// the state to send is assembled. advance() then steps the SlaveSystem,
// missed ticks included. The live slave (slave/main.cpp) and the offline
// Simulator both run this class; the edge only moves samples and records.
//
// Idealized mode bypasses the validator and the supervisor: every readable
// command is accepted, the hold factor is 1 and the status ACTIVE (the
// offline simulator before it ran the safety path).
//
// Pure: the caller passes the clocks and the link status; no allocation per tick.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "common/core/control/controller.hpp"
#include "common/core/link/link_port.hpp"
#include "common/core/safety/safety_supervisor.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/scenario/scenario.hpp"
#include "common/core/sim/slave_system.hpp"
#include "common/core/site/site_io.hpp"

namespace ffteleop {

struct SlaveSiteOptions {
  bool idealized = false;
  std::uint64_t stream_id = 1;  // this incarnation's state stream (never 0)
  // Whether tick() evaluates the controller's diagnostics (SlaveTick::diagnostics);
  // off, they stay empty (the offline simulator without a trace observer).
  bool diagnostics = true;
};

struct SlaveSiteInput {
  std::int64_t monotonic_ns = 0;                          // supervision
  std::int64_t wall_ns = 0;                               // stamps (wire, events)
  std::span<const InboundSample<ForceCommand>> commands;  // received this tick, in order
  CommandLinkStatus link;
};

struct SlaveTick {
  bool accepted_any = false;    // at least one command accepted this tick
  ForceCommand newest;          // the last accepted command (after the port's after_receive)
  ForceCommand channel_output;  // the port's effort output from `newest` (held)
  ForceCommand applied;         // what the controller got: channel_output × hold
                                // factor, then the port's correction (deliver)
  double hold_factor = 0.0;     // 0 in FAULT
  SupervisorOutput safety;      // the supervisor's decision (idealized: ACTIVE, 1)
  SlaveOutput output;           // reported: in FAULT the last finite output, zero Fc
  SlaveOutput raw_output;       // what the SlaveSystem computed this tick
  std::span<const double> diagnostics;  // of `applied` (diagnostic_specs()); empty in FAULT
                                        // and with SlaveSiteOptions::diagnostics off
  SlaveState state;                     // to send (after the link port)
  bool fault = false;                   // FAULT (latched)
};

class SlaveSite {
 public:
  SlaveSite(const Scenario& scenario, std::unique_ptr<Controller> controller,
            std::unique_ptr<SlavePort> port, SlaveSiteOptions options = {});

  // Validation, supervision, output and the state to send; the SlaveSystem
  // is not stepped yet. The result stays valid until the next call.
  const SlaveTick& tick(const SlaveSiteInput& in, SlaveSiteEvents& events);
  // Steps the SlaveSystem by 1 + min(missed, 100) periods on the tick's
  // applied command (the simulated robot keeps real time); a non-finite
  // state puts the slave in FAULT. Nothing in FAULT.
  void advance(int missed, SlaveSiteEvents& events);

  const SlaveTick& last() const { return tick_; }
  bool fault() const { return tick_.fault; }
  bool idealized() const { return options_.idealized; }
  const CommandValidator& validator() const { return validator_; }
  const SlaveSystem& system() const { return system_; }
  SlaveSystem& mutable_system() { return system_; }
  SlavePort& port() { return *port_; }

 private:
  SlaveSiteOptions options_;
  SlaveSystem system_;
  std::unique_ptr<SlavePort> port_;
  CommandValidator validator_;
  SafetySupervisor supervisor_;
  double dt_s_;
  std::int64_t start_ns_ = 0;
  bool started_ = false;
  std::uint64_t state_seq_ = 0;
  SlaveOutput last_good_;
  std::int64_t wall_ns_ = 0;  // of the last tick, for advance()'s events
  PortTime time_{};
  SlaveTick tick_;
};

}  // namespace ffteleop
