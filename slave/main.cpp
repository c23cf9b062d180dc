// ffteleop-slave: the robot side. A 1 kHz loop reads the newest command, lets
// the safety supervisor decide how much of it to apply, steps the controller
// and the simulated robot (the same SlaveSystem as `ffteleop sim`), publishes
// the state and records everything.
#include <array>
#include <cstdio>
#include <exception>
#include <iostream>
#include <span>

#include "common/core/control/controller_registry.hpp"
#include "common/core/link/link_layers.hpp"
#include "common/core/safety/safety_supervisor.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/core/sim/slave_system.hpp"
#include "common/core/site/slave_site.hpp"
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

// The slave site's events, to the recording (each sample with its verdict)
// and the EventMonitor (events and notices), as the loop wrote them inline.
class SlaveLoopEvents final : public SlaveSiteEvents {
 public:
  SlaveLoopEvents(RecordingWriter& recording, EventMonitor& monitor)
      : recording_(recording), monitor_(monitor) {}

  std::span<const dds::Received<ForceCommand>> batch;  // this tick's samples

  void command_verdict(std::size_t i, RejectReason reason) override {
    const dds::Received<ForceCommand>& r = batch[i];
    recording_.command_received(
        {r.sample, r.source_stamp_ns, r.reception_stamp_ns, reason == RejectReason::kNone, reason});
  }
  void rejected(std::int64_t wall_ns, RejectReason reason) override {
    monitor_.rejected(wall_ns, reason);
  }
  void rejected_on_wire(std::int64_t wall_ns, RejectReason reason, const char* field,
                        std::int64_t wire_value) override {
    monitor_.rejected_on_wire(wall_ns, reason, field, wire_value);
  }
  void status_changed(std::int64_t wall_ns, const SupervisorOutput& safety) override {
    monitor_.status_changed(wall_ns, safety);
  }
  void fault(std::int64_t wall_ns, const char* why) override { monitor_.fault(wall_ns, why); }

 private:
  RecordingWriter& recording_;
  EventMonitor& monitor_;
};

int run(int argc, char** argv) {
  SlaveOptions options;
  if (!options.parse(argc, argv)) return 0;
  const Scenario& scenario = options.scenario;

  // Stop signals, the notice thread, and (with --rt) the DDS threads' lower
  // SCHED_FIFO priority now; the loop's priority and pin only once the DDS
  // and recorder threads exist (docs/realtime.md, "Which thread gets what").
  live::LoopProgram program("ffteleop-slave", options.live.rt);
  dds::Participant participant = program.participant(options.live);
  dds::CommandReader commands(participant);
  dds::StateWriter states(participant);
  RecordingWriter recording = program.recording(options.live, options.header(argc, argv));

  // The slave end: validation, link port, safe hold, FAULT, the state to send
  // (common/core/site/slave_site.hpp, the same class `ffteleop sim` runs).
  const std::uint64_t stream_id = draw_stream_id();  // this incarnation's state stream
  SlaveSite site(scenario, make_controller(options.controller, scenario), make_slave_port(scenario),
                 {false, stream_id});
  EventMonitor monitor(recording, program.name(), &program.notices());  // DDS status → events
  SlaveLoopEvents events(recording, monitor);
  std::array<dds::Received<ForceCommand>, 64> batch;
  std::array<InboundSample<ForceCommand>, 64> inbound;

  const std::int64_t period_ns = step_ns(scenario);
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

    // Every received sample is recorded with its verdict (events.command_verdict).
    const std::size_t n = commands.take(batch);
    for (std::size_t i = 0; i < n; ++i) {
      inbound[i] = {batch[i].sample, batch[i].wire_valid, batch[i].wire_enum};
    }
    events.batch = std::span<const dds::Received<ForceCommand>>(batch.data(), n);
    const dds::EndpointStatus link = commands.status();
    monitor.update(wall_ns, link);
    const SlaveTick& tick =
        site.tick({now_ns,
                   wall_ns,
                   std::span<const InboundSample<ForceCommand>>(inbound.data(), n),
                   {link.deadline_missed_total, link.alive_writers > 0}},
                  events);

    // Publish, record, step (the simulated robot keeps real time: missed
    // ticks are integrated too; in FAULT it stays where it was last finite).
    states.write(tick.state);
    recording.state_sent(tick.state);
    DiagnosticValues diagnostics;  // none in FAULT
    if (!tick.fault) diagnostics.assign(tick.diagnostics);
    // The port's energy after this tick's deliver() (docs/passivity.md).
    recording.slave_step({wall_ns, tick.output, tick.applied, tick.state.status, tick.hold_factor,
                          diagnostics, now_ns, site.port().energy()});
    site.advance(missed, events);
    return go_on();
  });
  recording.event(rt::realtime_ns(), EventKind::kStop, rt::stop_signal(), "");
  std::uint64_t counts[kRejectReasonCount];
  for (int r = 0; r < kRejectReasonCount; ++r) {
    counts[r] = site.validator().rejected(static_cast<RejectReason>(r));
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
