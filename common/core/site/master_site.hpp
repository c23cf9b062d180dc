// One tick of the master end (docs/reliability.md, "What the master
// accepts"): the received states are validated (StateValidator: one slave
// stream, growing seq), the accepted ones pass the link port and the master
// controller and become what the operator perceives; the operator source
// makes Fh, Ḟh, F̈h and the phase; the master controller and the link port
// see the command before it is sent. advance() then steps the operator
// source, missed ticks included. The live master (master/main.cpp) and the
// offline Simulator both run this class.
//
// Idealized mode bypasses the validator: every readable state is accepted.
// Pure: the caller passes the clocks; no allocation per tick.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "common/core/link/link_port.hpp"
#include "common/core/master/master_controller.hpp"
#include "common/core/model/operator_model.hpp"
#include "common/core/model/operator_source.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/scenario/scenario.hpp"
#include "common/core/site/site_io.hpp"

namespace ffteleop {

struct MasterSiteOptions {
  bool idealized = false;
  std::uint64_t stream_id = 1;  // this incarnation's command stream (never 0)
};

struct MasterSiteInput {
  std::int64_t monotonic_ns = 0;  // validation (stream freshness), the source's time
  std::int64_t wall_ns = 0;       // stamps (wire, events)
  std::span<const InboundSample<SlaveState>> states;  // received this tick, in order
};

struct MasterTick {
  bool fresh = false;       // at least one state accepted this tick
  OperatorPerception seen;  // the newest accepted state (held between states)
  OperatorOutput op;        // the operator source's output on `seen`
  // What the channel shows the operator (the port's display(); `seen`
  // without a passivity layer): the operator source is stepped on it.
  OperatorPerception displayed;
  // The operator's hand: the displayed flow integrated by advance() from the
  // start (docs/passivity.md, "Transparency": position drift is this minus
  // the received position).
  double displayed_position_m = 0.0;
  ForceCommand command;  // to send (after the master controller and the link port)
};

class MasterSite {
 public:
  // `source` is not owned and must outlive the site.
  MasterSite(const Scenario& scenario, OperatorSource& source,
             std::unique_ptr<MasterController> controller, std::unique_ptr<MasterPort> port,
             MasterSiteOptions options = {});

  // The monotonic time the source's t = 0 is at; by default the first tick's.
  void set_start(std::int64_t monotonic_ns) {
    start_ns_ = monotonic_ns;
    started_ = true;
  }
  const MasterTick& tick(const MasterSiteInput& in, MasterSiteEvents& events);
  // Steps the operator source by 1 + min(missed, 100) periods with the
  // perception held.
  void advance(int missed);

  const MasterTick& last() const { return tick_; }
  const StateValidator& validator() const { return validator_; }
  double time_s() const { return time_.t_s; }
  MasterPort& port() { return *port_; }
  MasterController& controller() { return *controller_; }

 private:
  MasterSiteOptions options_;
  OperatorSource& source_;
  std::unique_ptr<MasterController> controller_;
  std::unique_ptr<MasterPort> port_;
  StateValidator validator_;
  double dt_s_;
  std::int64_t start_ns_ = 0;
  bool started_ = false;
  std::uint64_t command_seq_ = 0;
  PortTime time_{};
  MasterTick tick_;
};

}  // namespace ffteleop
