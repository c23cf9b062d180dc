#include "common/core/site/slave_site.hpp"

#include <algorithm>

#include "common/core/sim/simulator.hpp"

namespace ffteleop {

SlaveSite::SlaveSite(const Scenario& scenario, std::unique_ptr<Controller> controller,
                     std::unique_ptr<SlavePort> port, SlaveSiteOptions options)
    : options_(options),
      system_(scenario, std::move(controller)),
      port_(std::move(port)),
      validator_(scenario.safety),
      supervisor_(scenario.safety),
      dt_s_(static_cast<double>(step_ns(scenario)) * 1e-9),
      last_good_(system_.output(ForceCommand{})) {
  time_.dt_s = dt_s_;
}

const SlaveTick& SlaveSite::tick(const SlaveSiteInput& in, SlaveSiteEvents& events) {
  if (!started_) {
    start_ns_ = in.monotonic_ns;
    started_ = true;
  }
  time_.t_s = static_cast<double>(in.monotonic_ns - start_ns_) * 1e-9;
  wall_ns_ = in.wall_ns;
  SlaveTick& t = tick_;

  // Newest valid command; every received sample gets its verdict.
  t.accepted_any = false;
  for (std::size_t i = 0; i < in.commands.size(); ++i) {
    const InboundSample<ForceCommand>& received = in.commands[i];
    // A sample whose enum has no meaning is refused unread.
    const bool readable = received.wire_valid;
    RejectReason reason = RejectReason::kBadEnum;
    if (readable && options_.idealized) {
      reason = RejectReason::kNone;
      validator_.count(reason);
    } else if (readable) {
      reason = validator_.check(received.sample, in.monotonic_ns, in.wall_ns);
    } else {
      validator_.count(RejectReason::kBadEnum);
    }
    events.command_verdict(i, reason);
    if (!readable) {
      events.rejected_on_wire(in.wall_ns, reason, "phase", received.wire_enum);
    } else if (reason != RejectReason::kNone) {
      events.rejected(in.wall_ns, reason);
    }
    if (reason == RejectReason::kNone) {
      t.newest = received.sample;
      port_->after_receive(t.newest, time_);
      t.accepted_any = true;
    }
  }

  // The channel's effort output from the newest command (held between
  // commands), then the hold factor, then the port's correction: the port
  // counts the effort that actually enters the slave (docs/passivity.md).
  const SlaveFlow flow{system_.state()[1], last_good_.acceleration_mps2};
  t.channel_output = t.newest;
  port_->channel_output(t.channel_output, flow, time_);

  if (options_.idealized) {
    t.safety = SupervisorOutput{SlaveStatus::kActive, 1.0, false, HoldCause::kNone};
  } else {
    t.safety = supervisor_.update({in.monotonic_ns, t.accepted_any, in.link.deadline_missed_total,
                                   in.link.writer_alive, t.channel_output.force_n});
    if (t.safety.status_changed) events.status_changed(in.wall_ns, t.safety);
  }

  // In FAULT the applied command is zero and the state reports the last
  // finite output, so the master sees FAULT (docs/reliability.md).
  t.applied = SafetySupervisor::apply(t.channel_output, t.fault ? 0.0 : t.safety.hold_factor);
  port_->deliver(t.applied, flow, time_);
  t.raw_output = system_.output(t.applied);
  t.output = t.raw_output;
  if (!t.fault && !is_finite(t.output)) {
    t.fault = true;
    events.fault(in.wall_ns, "non-finite controller output: controller diverged");
    t.applied = SafetySupervisor::apply(t.channel_output, 0.0);
  }
  t.hold_factor = t.fault ? 0.0 : t.safety.hold_factor;
  if (t.fault) {
    t.output = last_good_;
    t.output.control_force_n = 0.0;
    t.output.control_force_dot_nps = 0.0;
  } else {
    last_good_ = t.output;
  }

  SlaveState& state = t.state;
  state.seq = ++state_seq_;
  state.stamp_ns = in.wall_ns;
  state.stream_id = options_.stream_id;
  state.command_seq = t.newest.seq;
  state.command_stamp_ns = t.newest.stamp_ns;
  state.position_m = t.output.position_m;
  state.velocity_mps = t.output.velocity_mps;
  state.acceleration_mps2 = t.output.acceleration_mps2;
  state.measured_force_n = t.output.measured_force_n;
  state.control_force_n = t.output.control_force_n;
  state.desired_force_n = t.output.desired.force_n;
  state.status = t.fault ? SlaveStatus::kFault : t.safety.status;
  port_->before_send(state, time_);
  t.diagnostics =
      t.fault || !options_.diagnostics ? std::span<const double>{} : system_.diagnostics(t.applied);
  return t;
}

void SlaveSite::advance(int missed, SlaveSiteEvents& events) {
  if (tick_.fault) return;  // the simulated robot stays where it was last finite
  for (int step = 0; step <= std::min(missed, 100); ++step) system_.step(tick_.applied, dt_s_);
  if (!system_.is_finite()) {
    tick_.fault = true;
    events.fault(wall_ns_, "non-finite robot state: controller diverged");
  }
}

}  // namespace ffteleop
