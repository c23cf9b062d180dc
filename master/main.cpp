// ffteleop-master: the operator side. A 1 kHz loop runs the operator model on
// the state it receives (delayed by the network), publishes force commands with
// Fh's exact derivatives, records everything, and reports when the slave is lost.
#include <array>
#include <exception>
#include <iostream>
#include <optional>

#include "common/core/model/operator_model.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/cli/program_options.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/dds/endpoints.hpp"
#include "common/edge/live/event_monitor.hpp"
#include "common/edge/live/loop_program.hpp"
#include "common/edge/record/recording_writer.hpp"
#include "common/edge/rt/realtime.hpp"
#include "common/edge/rt/stream_id.hpp"
#include "master/master_options.hpp"

namespace ffteleop {
namespace {

int run(int argc, char** argv) {
  MasterOptions options;
  if (!options.parse(argc, argv)) return 0;
  const Scenario& scenario = options.scenario;

  // Stop signals and the notice thread now; real time only for the loop
  // thread, once the DDS and recorder threads exist (docs/realtime.md).
  live::LoopProgram program("ffteleop-master", options.live.rt);
  dds::Participant participant = program.participant(options.live);
  dds::CommandWriter commands(participant);
  dds::StateReader states(participant);
  // The operator source (--operator, docs/operator-sources.md); with a device,
  // its samples come from ffteleop/operator_force.
  OperatorSourceSet operator_source = make_operator_source(options);
  std::optional<dds::OperatorForceReader> device_reader;
  if (operator_source.device != nullptr) device_reader.emplace(participant);
  RecordingWriter recording = program.recording(options.live, options.header(argc, argv));
  EventMonitor monitor(recording, program.name(), &program.notices());

  // Start the operator's clock only once the slave listens, or its first
  // commands would be lost to discovery (which can take seconds, docs/platform.md).
  if (!commands.wait_for_match(options.wait_for_slave) ||
      !states.wait_for_match(options.wait_for_slave)) {
    throw std::runtime_error("no slave matched on DDS domain " +
                             std::to_string(options.live.domain_id) + " within " +
                             std::to_string(options.wait_for_slave.count()) + " ms");
  }
  if (device_reader && !device_reader->wait_for_match(options.wait_for_slave)) {
    throw std::runtime_error(
        "--operator device: no device publishing ffteleop/operator_force "
        "on DDS domain " +
        std::to_string(options.live.domain_id) + " within " +
        std::to_string(options.wait_for_slave.count()) + " ms");
  }

  OperatorSource& op_source = *operator_source.source;
  std::array<dds::Received<OperatorForceSample>, 64> device_batch;  // preallocated
  bool device_stale = false;
  OperatorPerception seen{scenario.plant.initial_position_m, scenario.plant.initial_velocity_mps,
                          0.0};
  StateValidator validator(scenario.safety.command_timeout_s);
  SlaveWatch slave_watch(scenario.safety.command_timeout_s);  // slave loss on our own deadline
  std::array<dds::Received<SlaveState>, 64> batch;
  std::uint64_t command_seq = 0;
  const std::uint64_t stream_id = draw_stream_id();  // this incarnation's command stream

  const std::int64_t period_ns = step_ns(scenario);
  const double dt_s = static_cast<double>(period_ns) * 1e-9;
  const std::int64_t ticks = std::llround(options.duration_s / dt_s);
  recording.event(rt::realtime_ns(), EventKind::kStart, 0.0, "");
  program.enter_realtime();  // this thread only: every other one exists now
  const std::int64_t start_monotonic_ns = rt::monotonic_ns();
  program.run_loop(period_ns, std::max<std::int64_t>(ticks, 0), [&](const live::Tick& loop_tick) {
    const int missed = loop_tick.missed;
    const std::int64_t now_ns = rt::realtime_ns();
    const std::int64_t monotonic_ns = rt::monotonic_ns();
    if (missed > 0) recording.event(now_ns, EventKind::kLoopOverrun, missed, "");

    // What the operator sees: the newest valid state of one slave stream (a
    // restarted slave is a new stream, heard once the old one is silent).
    bool fresh = false;
    const std::size_t n = states.take(batch);
    for (std::size_t i = 0; i < n; ++i) {
      // A sample whose enum has no meaning is recorded and refused unread.
      const bool readable = batch[i].wire_valid;
      const RejectReason reason =
          readable ? validator.check(batch[i].sample, monotonic_ns) : RejectReason::kBadEnum;
      if (!readable) validator.count(RejectReason::kBadEnum);
      recording.state_received({batch[i].sample, batch[i].source_stamp_ns,
                                batch[i].reception_stamp_ns, reason == RejectReason::kNone,
                                reason});
      if (!readable) {
        monitor.rejected_on_wire(now_ns, reason, "status", batch[i].wire_enum);
        continue;
      }
      if (reason != RejectReason::kNone) {
        monitor.rejected(now_ns, reason);
        continue;
      }
      const SlaveState& s = batch[i].sample;
      seen = {s.position_m, s.velocity_mps, s.acceleration_mps2};
      slave_watch.slave_status(now_ns, s.status, monitor);
      fresh = true;
    }
    const dds::EndpointStatus link = states.status();
    monitor.update(now_ns, link);
    slave_watch.update(monotonic_ns, now_ns, fresh, link, monitor);

    // The source's time: seconds since the loop started, on the monotonic clock.
    const double t_s = static_cast<double>(monotonic_ns - start_monotonic_ns) * 1e-9;
    if (operator_source.device != nullptr) {
      const std::size_t m = device_reader->take(device_batch);
      for (std::size_t i = 0; i < m; ++i) operator_source.device->push(device_batch[i].sample);
    }
    const OperatorOutput op = op_source.output(t_s, seen);
    if (operator_source.device != nullptr && operator_source.device->stale() != device_stale) {
      device_stale = operator_source.device->stale();
      recording.event(
          now_ns, EventKind::kInfo, device_stale ? 1.0 : 0.0,
          device_stale ? "operator device stale: zero force commanded" : "operator device fresh");
    }
    ForceCommand command;
    command.seq = ++command_seq;
    command.stamp_ns = now_ns;
    command.force_n = op.force_n;
    command.force_dot_nps = op.force_dot_nps;
    command.force_ddot_nps2 = op.force_ddot_nps2;
    command.phase = op.phase;
    command.stream_id = stream_id;
    commands.write(command);
    recording.command_sent(command, now_ns);
    for (int step = 0; step <= std::min(missed, 100); ++step) {
      op_source.step(t_s + step * dt_s, seen, dt_s);
    }
    return true;
  });
  recording.event(rt::realtime_ns(), EventKind::kStop, rt::stop_signal(), "");
  std::uint64_t counts[kRejectReasonCount];
  for (int r = 0; r < kRejectReasonCount; ++r) {
    counts[r] = validator.rejected(static_cast<RejectReason>(r));
  }
  monitor.print_summary("states", counts);
  if (operator_source.device != nullptr) {
    const ExternalDeviceSource& d = *operator_source.device;
    std::cerr << "ffteleop-master: operator device: stale " << d.stale_transitions()
              << " times, derivatives saturated " << d.saturated_derivatives()
              << " times, samples rejected:";
    for (int r = 1; r < kRejectReasonCount; ++r) {
      const std::uint64_t c = d.rejected(static_cast<RejectReason>(r));
      if (c > 0) std::cerr << " " << reject_reason_name(static_cast<RejectReason>(r)) << " " << c;
    }
    std::cerr << "\n";
  }
  recording.close();
  return 0;
}

}  // namespace
}  // namespace ffteleop

int main(int argc, char** argv) {
  return ffteleop::live::program_main("ffteleop-master", argc, argv, ffteleop::run);
}
