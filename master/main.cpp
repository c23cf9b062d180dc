// ffteleop-master: the operator side. A 1 kHz loop runs the operator model on
// the state it receives (delayed by the network), publishes force commands with
// Fh's exact derivatives, records everything, and reports when the slave is lost.
#include <array>
#include <exception>
#include <iostream>
#include <optional>
#include <span>

#include "common/core/link/link_layers.hpp"
#include "common/core/master/master_controller.hpp"
#include "common/core/model/operator_model.hpp"
#include "common/core/safety/sample_validator.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/core/site/master_site.hpp"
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

// The master site's events, to the recording (each sample with its verdict),
// the EventMonitor and the SlaveWatch, as the loop wrote them inline.
class MasterLoopEvents final : public MasterSiteEvents {
 public:
  MasterLoopEvents(RecordingWriter& recording, EventMonitor& monitor, SlaveWatch& watch)
      : recording_(recording), monitor_(monitor), watch_(watch) {}

  std::span<const dds::Received<SlaveState>> batch;  // this tick's samples

  void state_verdict(std::size_t i, RejectReason reason) override {
    const dds::Received<SlaveState>& r = batch[i];
    recording_.state_received(
        {r.sample, r.source_stamp_ns, r.reception_stamp_ns, reason == RejectReason::kNone, reason});
  }
  void rejected(std::int64_t wall_ns, RejectReason reason) override {
    monitor_.rejected(wall_ns, reason);
  }
  void rejected_on_wire(std::int64_t wall_ns, RejectReason reason, const char* field,
                        std::int64_t wire_value) override {
    monitor_.rejected_on_wire(wall_ns, reason, field, wire_value);
  }
  void state_accepted(std::int64_t wall_ns, const SlaveState& state) override {
    watch_.slave_status(wall_ns, state.status, monitor_);
  }

 private:
  RecordingWriter& recording_;
  EventMonitor& monitor_;
  SlaveWatch& watch_;
};

int run(int argc, char** argv) {
  MasterOptions options;
  if (!options.parse(argc, argv)) return 0;
  const Scenario& scenario = options.scenario;

  // The operator source (--operator, docs/operator-sources.md), checked before
  // anything joins DDS: a bad profile is refused without touching the
  // network. With a device, its samples come from ffteleop/operator_force.
  OperatorSourceSet operator_source = make_operator_source(options);
  if (!operator_source.warning.empty()) {
    std::cerr << "ffteleop-master: warning: " << operator_source.warning << "\n";
  }

  // Stop signals, the notice thread, and (with --rt) the DDS threads' lower
  // SCHED_FIFO priority now; the loop's priority and pin only once the DDS
  // and recorder threads exist (docs/realtime.md, "Which thread gets what").
  live::LoopProgram program("ffteleop-master", options.live.rt);
  dds::Participant participant = program.participant(options.live);
  dds::CommandWriter commands(participant);
  dds::StateReader states(participant);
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
  SlaveWatch slave_watch(scenario.safety.command_timeout_s);  // slave loss on our own deadline
  // The master end: state validation, link port, master controller, the
  // operator source, the command (common/core/site/master_site.hpp, the same
  // class `ffteleop sim` runs).
  const std::uint64_t stream_id = draw_stream_id();  // this incarnation's command stream
  MasterSite site(scenario, op_source, make_master_controller(scenario), make_master_port(scenario),
                  {false, stream_id});
  MasterLoopEvents events(recording, monitor, slave_watch);
  std::array<dds::Received<SlaveState>, 64> batch;
  std::array<InboundSample<SlaveState>, 64> inbound;

  const std::int64_t period_ns = step_ns(scenario);
  const double dt_s = static_cast<double>(period_ns) * 1e-9;
  const std::int64_t ticks = std::llround(options.duration_s / dt_s);
  recording.event(rt::realtime_ns(), EventKind::kStart, 0.0, "");
  program.enter_realtime();  // this thread only: every other one exists now
  const std::int64_t start_monotonic_ns = rt::monotonic_ns();
  site.set_start(start_monotonic_ns);  // the source's t = 0
  program.run_loop(period_ns, std::max<std::int64_t>(ticks, 0), [&](const live::Tick& loop_tick) {
    const int missed = loop_tick.missed;
    const std::int64_t now_ns = rt::realtime_ns();
    const std::int64_t monotonic_ns = rt::monotonic_ns();
    if (missed > 0) recording.event(now_ns, EventKind::kLoopOverrun, missed, "");

    // The device's samples first: the source's output() reads them.
    if (operator_source.device != nullptr) {
      const std::size_t m = device_reader->take(device_batch);
      for (std::size_t i = 0; i < m; ++i) operator_source.device->push(device_batch[i].sample);
    }
    // What the operator sees: the newest valid state of one slave stream (a
    // restarted slave is a new stream, heard once the old one is silent);
    // every received sample is recorded with its verdict (events.state_verdict).
    const std::size_t n = states.take(batch);
    for (std::size_t i = 0; i < n; ++i) {
      inbound[i] = {batch[i].sample, batch[i].wire_valid, batch[i].wire_enum};
    }
    events.batch = std::span<const dds::Received<SlaveState>>(batch.data(), n);
    const MasterTick& tick = site.tick(
        {monotonic_ns, now_ns, std::span<const InboundSample<SlaveState>>(inbound.data(), n)},
        events);
    const dds::EndpointStatus link = states.status();
    monitor.update(now_ns, link);
    slave_watch.update(monotonic_ns, now_ns, tick.fresh, link, monitor);

    if (operator_source.device != nullptr && operator_source.device->stale() != device_stale) {
      device_stale = operator_source.device->stale();
      recording.event(
          now_ns, EventKind::kInfo, device_stale ? 1.0 : 0.0,
          device_stale ? "operator device stale: zero force commanded" : "operator device fresh");
    }
    commands.write(tick.command);
    recording.command_sent(tick.command, now_ns);
    site.advance(missed);
    return true;
  });
  recording.event(rt::realtime_ns(), EventKind::kStop, rt::stop_signal(), "");
  std::uint64_t counts[kRejectReasonCount];
  for (int r = 0; r < kRejectReasonCount; ++r) {
    counts[r] = site.validator().rejected(static_cast<RejectReason>(r));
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
