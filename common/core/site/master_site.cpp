#include "common/core/site/master_site.hpp"

#include <algorithm>

#include "common/core/sim/simulator.hpp"

namespace ffteleop {

MasterSite::MasterSite(const Scenario& scenario, OperatorSource& source,
                       std::unique_ptr<MasterController> controller,
                       std::unique_ptr<MasterPort> port, MasterSiteOptions options)
    : options_(options),
      source_(source),
      controller_(std::move(controller)),
      port_(std::move(port)),
      validator_(scenario.safety.command_timeout_s),
      dt_s_(static_cast<double>(step_ns(scenario)) * 1e-9) {
  time_.dt_s = dt_s_;
  tick_.seen = {scenario.plant.initial_position_m, scenario.plant.initial_velocity_mps, 0.0};
  tick_.displayed = tick_.seen;
  tick_.displayed_position_m = scenario.plant.initial_position_m;
}

const MasterTick& MasterSite::tick(const MasterSiteInput& in, MasterSiteEvents& events) {
  if (!started_) {
    start_ns_ = in.monotonic_ns;
    started_ = true;
  }
  time_.t_s = static_cast<double>(in.monotonic_ns - start_ns_) * 1e-9;
  MasterTick& t = tick_;

  // What the operator sees: the newest valid state of one slave stream (a
  // restarted slave is a new stream, heard once the old one is silent).
  t.fresh = false;
  for (std::size_t i = 0; i < in.states.size(); ++i) {
    const InboundSample<SlaveState>& received = in.states[i];
    const bool readable = received.wire_valid;
    RejectReason reason = RejectReason::kBadEnum;
    if (readable && options_.idealized) {
      reason = RejectReason::kNone;
      validator_.count(reason);
    } else if (readable) {
      reason = validator_.check(received.sample, in.monotonic_ns);
    } else {
      validator_.count(RejectReason::kBadEnum);
    }
    events.state_verdict(i, reason);
    if (!readable) {
      events.rejected_on_wire(in.wall_ns, reason, "status", received.wire_enum);
      continue;
    }
    if (reason != RejectReason::kNone) {
      events.rejected(in.wall_ns, reason);
      continue;
    }
    SlaveState s = received.sample;
    port_->after_receive(s, time_);
    controller_->on_state(s, time_);
    t.seen = {s.position_m, s.velocity_mps, s.acceleration_mps2};
    events.state_accepted(in.wall_ns, s);
    t.fresh = true;
  }

  t.op = source_.output(time_.t_s, t.seen);
  // The flow the channel shows the operator this tick (docs/passivity.md):
  // the held state, or what the port makes of it given the operator's effort.
  t.displayed = t.seen;
  port_->display(t.displayed, t.op.force_n, time_);
  ForceCommand& command = t.command;
  command.seq = ++command_seq_;
  command.stamp_ns = in.wall_ns;
  command.force_n = t.op.force_n;
  command.force_dot_nps = t.op.force_dot_nps;
  command.force_ddot_nps2 = t.op.force_ddot_nps2;
  command.phase = t.op.phase;
  command.stream_id = options_.stream_id;
  controller_->on_command(command, time_);
  port_->before_send(command, time_);
  return t;
}

void MasterSite::advance(int missed) {
  for (int step = 0; step <= std::min(missed, 100); ++step) {
    source_.step(time_.t_s + step * dt_s_, tick_.displayed, dt_s_);
    tick_.displayed_position_m += tick_.displayed.velocity_mps * dt_s_;
  }
}

}  // namespace ffteleop
