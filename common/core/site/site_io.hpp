// What the two ends (SlaveSite, MasterSite) take from their link each tick,
// and the small event sinks through which they report (docs/reliability.md).
// The edge implements the sinks (the live loops: recording and EventMonitor;
// the offline simulator: nothing or counters). Pure; no allocation.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/core/model/samples.hpp"
#include "common/core/safety/safety_supervisor.hpp"
#include "common/core/safety/sample_validator.hpp"

namespace ffteleop {

// One sample the link delivered this tick.
template <typename Sample>
struct InboundSample {
  Sample sample{};
  // False: an enum field had no meaning on the wire; the sample is refused
  // unread as bad_enum and `wire_enum` is the value received.
  bool wire_valid = true;
  std::int64_t wire_enum = 0;
};

// What the slave's supervisor needs of the command link (DDS status live,
// emulated on virtual time offline).
struct CommandLinkStatus {
  std::uint64_t deadline_missed_total = 0;  // requested-deadline misses so far
  bool writer_alive = true;                 // the command writer's liveliness
};

class SlaveSiteEvents {
 public:
  virtual ~SlaveSiteEvents() = default;
  // Every received sample of the tick, in order, with its verdict (kNone:
  // accepted), before its rejection event if any.
  virtual void command_verdict(std::size_t /*index*/, RejectReason /*reason*/) {}
  virtual void rejected(std::int64_t /*wall_ns*/, RejectReason /*reason*/) {}
  // A sample refused unread; `field` names the enum ("phase").
  virtual void rejected_on_wire(std::int64_t /*wall_ns*/, RejectReason /*reason*/,
                                const char* /*field*/, std::int64_t /*wire_value*/) {}
  virtual void status_changed(std::int64_t /*wall_ns*/, const SupervisorOutput& /*safety*/) {}
  // The slave entered FAULT; `why` is a string literal.
  virtual void fault(std::int64_t /*wall_ns*/, const char* /*why*/) {}
};

class MasterSiteEvents {
 public:
  virtual ~MasterSiteEvents() = default;
  virtual void state_verdict(std::size_t /*index*/, RejectReason /*reason*/) {}
  virtual void rejected(std::int64_t /*wall_ns*/, RejectReason /*reason*/) {}
  virtual void rejected_on_wire(std::int64_t /*wall_ns*/, RejectReason /*reason*/,
                                const char* /*field*/, std::int64_t /*wire_value*/) {}
  // An accepted state, as the operator perceives it (after the link port and
  // the master controller).
  virtual void state_accepted(std::int64_t /*wall_ns*/, const SlaveState& /*state*/) {}
};

}  // namespace ffteleop
