// ffteleop-slave: the robot side. A 1 kHz loop reads the newest command, lets
// the safety supervisor decide how much of it to apply, steps the controller
// and the simulated robot (the same SlaveSystem as `ffteleop sim`), publishes
// the state and records everything.
#include <array>
#include <cstdio>
#include <exception>
#include <iostream>

#include "common/core/control/controller_registry.hpp"
#include "common/core/safety/safety_supervisor.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/core/sim/slave_system.hpp"
#include "common/edge/cli/program_options.hpp"
#include "common/edge/cli/scenario_options.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/dds/endpoints.hpp"
#include "common/edge/live/event_monitor.hpp"
#include "common/edge/live/loop_program.hpp"
#include "common/edge/record/recording_writer.hpp"
#include "common/edge/rt/realtime.hpp"
#include "common/edge/rt/stream_id.hpp"
#include "slave/slave_options.hpp"

namespace ffteleop {
namespace {

int run(int argc, char** argv) {
  SlaveOptions options;
  if (!options.parse(argc, argv)) return 0;
  const Scenario& scenario = options.scenario;

  // Stop signals and the notice thread now; real time only for the loop
  // thread, once the DDS and recorder threads exist (docs/realtime.md).
  live::LoopProgram program("ffteleop-slave", options.live.rt);
  dds::Participant participant = program.participant(options.live);
  dds::CommandReader commands(participant);
  dds::StateWriter states(participant);
  RecordingWriter recording = program.recording(options.live, options.header(argc, argv));

  SlaveSystem slave(scenario, make_controller(options.controller, scenario));
  CommandValidator validator(scenario.safety);
  SafetySupervisor supervisor(scenario.safety);
  EventMonitor monitor(recording, program.name(), &program.notices());  // DDS status → events
  std::array<dds::Received<ForceCommand>, 64> batch;
  ForceCommand newest;  // last accepted command; zero force until the first
  const std::uint64_t stream_id = draw_stream_id();  // this incarnation's state stream
  std::uint64_t state_seq = 0;
  bool fault = false;
  SlaveOutput last_good = slave.output(ForceCommand{});  // what a FAULT state reports

  const std::int64_t period_ns = step_ns(scenario);
  const double dt_s = static_cast<double>(period_ns) * 1e-9;
  program.enter_realtime();  // this thread only: every other one exists now
  const std::int64_t end_ns =
      options.duration_s > 0 ? rt::monotonic_ns() + seconds_to_ns(options.duration_s) : 0;
  recording.event(rt::realtime_ns(), EventKind::kStart, 0.0, options.controller);
  // One tick; false once --duration is over.
  const auto go_on = [&] { return end_ns == 0 || rt::monotonic_ns() < end_ns; };
  program.run_loop(period_ns, [&](const live::Tick& loop_tick) {
    const int missed = loop_tick.missed;
    // Supervision runs on the monotonic clock; the wall clock only stamps
    // the wire and the recording (docs/reliability.md, "Clocks").
    const std::int64_t now_ns = rt::monotonic_ns();
    const std::int64_t wall_ns = rt::realtime_ns();
    if (missed > 0) recording.event(wall_ns, EventKind::kLoopOverrun, missed, "");

    // Newest valid command; every received sample is recorded with its verdict.
    bool accepted = false;
    const std::size_t n = commands.take(batch);
    for (std::size_t i = 0; i < n; ++i) {
      // A sample whose enum has no meaning is recorded and refused unread.
      const bool readable = batch[i].wire_valid;
      const RejectReason reason =
          readable ? validator.check(batch[i].sample, now_ns, wall_ns) : RejectReason::kBadEnum;
      if (!readable) validator.count(RejectReason::kBadEnum);
      recording.command_received({batch[i].sample, batch[i].source_stamp_ns,
                                  batch[i].reception_stamp_ns, reason == RejectReason::kNone,
                                  reason});
      if (!readable) {
        monitor.rejected_on_wire(wall_ns, reason, "phase", batch[i].wire_enum);
      } else if (reason != RejectReason::kNone) {
        monitor.rejected(wall_ns, reason);
      }
      if (reason == RejectReason::kNone) {
        newest = batch[i].sample;
        accepted = true;
      }
    }
    const dds::EndpointStatus link = commands.status();
    monitor.update(wall_ns, link);
    const SupervisorOutput safety = supervisor.update(
        {now_ns, accepted, link.deadline_missed_total, link.alive_writers > 0, newest.force_n});
    if (safety.status_changed) monitor.status_changed(wall_ns, safety);

    // Apply, publish, record, step. In FAULT the applied command is zero and
    // the state reports the last finite output, so the master sees FAULT.
    ForceCommand applied = SafetySupervisor::apply(newest, fault ? 0.0 : safety.hold_factor);
    SlaveOutput out = slave.output(applied);
    if (!fault && !is_finite(out)) {
      fault = true;
      monitor.fault(wall_ns, "non-finite controller output: controller diverged");
      applied = SafetySupervisor::apply(newest, 0.0);
    }
    const double hold_factor = fault ? 0.0 : safety.hold_factor;
    if (fault) {
      out = last_good;
      out.control_force_n = 0.0;
      out.control_force_dot_nps = 0.0;
    } else {
      last_good = out;
    }
    SlaveState state;
    state.seq = ++state_seq;
    state.stamp_ns = wall_ns;
    state.stream_id = stream_id;
    state.command_seq = newest.seq;
    state.command_stamp_ns = newest.stamp_ns;
    state.position_m = out.position_m;
    state.velocity_mps = out.velocity_mps;
    state.acceleration_mps2 = out.acceleration_mps2;
    state.measured_force_n = out.measured_force_n;
    state.control_force_n = out.control_force_n;
    state.desired_force_n = out.desired.force_n;
    state.status = fault ? SlaveStatus::kFault : safety.status;
    states.write(state);
    recording.state_sent(state);
    DiagnosticValues diagnostics;  // none in FAULT
    if (!fault) diagnostics.assign(slave.diagnostics(applied));
    recording.slave_step({wall_ns, out, applied, state.status, hold_factor, diagnostics, now_ns});
    if (fault) return go_on();  // the simulated robot stays where it was last finite
    // The simulated robot keeps real time: missed ticks are integrated too.
    for (int step = 0; step <= std::min(missed, 100); ++step) slave.step(applied, dt_s);
    if (!slave.is_finite()) {
      fault = true;
      monitor.fault(wall_ns, "non-finite robot state: controller diverged");
    }
    return go_on();
  });
  recording.event(rt::realtime_ns(), EventKind::kStop, rt::stop_signal(), "");
  std::uint64_t counts[kRejectReasonCount];
  for (int r = 0; r < kRejectReasonCount; ++r) {
    counts[r] = validator.rejected(static_cast<RejectReason>(r));
  }
  monitor.print_summary("commands", counts);
  recording.close();
  return 0;
}

}  // namespace
}  // namespace ffteleop

int main(int argc, char** argv) {
  return ffteleop::live::program_main("ffteleop-slave", argc, argv, ffteleop::run);
}
