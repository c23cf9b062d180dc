#include "common/core/sim/simulator.hpp"

#include <array>
#include <cmath>

#include "common/core/control/controller_registry.hpp"
#include "common/core/link/link_layers.hpp"
#include "common/core/master/master_controller.hpp"
#include "common/core/model/operator_model_source.hpp"
#include "common/core/site/master_site.hpp"
#include "common/core/site/slave_site.hpp"

namespace ffteleop {

namespace {

// Stream ids of the one master and the one slave incarnation offline (any
// non-zero value; live ones are drawn at start-up).
constexpr std::uint64_t kMasterStreamId = 1;
constexpr std::uint64_t kSlaveStreamId = 2;

// At most this many samples a channel hands over per tick offline.
constexpr std::size_t kMaxSamplesPerTick = 64;

// Fast DDS's requested-deadline counter on virtual time: armed by the first
// sample, one miss per period that passes without a sample (any sample: the
// reader does not know which ones the validator will refuse).
class DeadlineCounter {
 public:
  explicit DeadlineCounter(std::int64_t period_ns) : period_ns_(period_ns) {}
  std::uint64_t update(std::int64_t now_ns, bool received) {
    if (received) {
      armed_ = true;
      next_ns_ = now_ns + period_ns_;
    } else if (armed_) {
      while (now_ns >= next_ns_) {
        ++missed_;
        next_ns_ += period_ns_;
      }
    }
    return missed_;
  }

 private:
  std::int64_t period_ns_;
  bool armed_ = false;
  std::int64_t next_ns_ = 0;
  std::uint64_t missed_ = 0;
};

class CountingSlaveEvents final : public SlaveSiteEvents {
 public:
  void status_changed(std::int64_t, const SupervisorOutput& safety) override {
    if (safety.status == SlaveStatus::kSafeHold) ++safe_hold_entries;
  }
  std::uint64_t safe_hold_entries = 0;
};

// Forward to a hook the caller owns (SimulatorOptions).
class BorrowedMasterPort final : public MasterPort {
 public:
  explicit BorrowedMasterPort(MasterPort& p) : p_(p) {}
  void before_send(ForceCommand& c, const PortTime& t) override { p_.before_send(c, t); }
  void after_receive(SlaveState& s, const PortTime& t) override { p_.after_receive(s, t); }
  void display(OperatorPerception& seen, double effort_n, const PortTime& t) override {
    p_.display(seen, effort_n, t);
  }
  PortEnergy energy() const override { return p_.energy(); }

 private:
  MasterPort& p_;
};

class BorrowedSlavePort final : public SlavePort {
 public:
  explicit BorrowedSlavePort(SlavePort& p) : p_(p) {}
  void after_receive(ForceCommand& c, const PortTime& t) override { p_.after_receive(c, t); }
  void channel_output(ForceCommand& c, const SlaveFlow& f, const PortTime& t) override {
    p_.channel_output(c, f, t);
  }
  void deliver(ForceCommand& c, const SlaveFlow& f, const PortTime& t) override {
    p_.deliver(c, f, t);
  }
  void before_send(SlaveState& s, const PortTime& t) override { p_.before_send(s, t); }
  PortEnergy energy() const override { return p_.energy(); }

 private:
  SlavePort& p_;
};

class BorrowedMasterController final : public MasterController {
 public:
  explicit BorrowedMasterController(MasterController& c) : c_(c) {}
  void on_state(SlaveState& s, const PortTime& t) override { c_.on_state(s, t); }
  void on_command(ForceCommand& c, const PortTime& t) override { c_.on_command(c, t); }

 private:
  MasterController& c_;
};

}  // namespace

std::int64_t seconds_to_ns(double seconds) { return std::llround(seconds * 1e9); }

std::int64_t step_ns(const Scenario& scenario) { return seconds_to_ns(scenario.simulation.step_s); }

SimulationLinks constant_delay_links(const Scenario& scenario) {
  const std::int64_t period = step_ns(scenario);
  SimulationLinks links;
  links.forward = std::make_unique<ConstantDelayChannel<ForceCommand>>(
      seconds_to_ns(scenario.link.forward_delay_s), period);
  links.backward = std::make_unique<ConstantDelayChannel<SlaveState>>(
      seconds_to_ns(scenario.link.backward_delay_s), period);
  return links;
}

Simulator::Simulator(const Scenario& scenario, std::string controller, SimulationLinks links,
                     SimulatorOptions options)
    : scenario_(scenario),
      controller_(std::move(controller)),
      links_(std::move(links)),
      options_(options) {
  controller_registry().at(controller_);  // an unknown name fails here, not in run()
  link_layers().at(scenario_.passivity.method);
  master_controllers().at(scenario_.master.controller);
}

SimulationResult Simulator::run(TraceObserver* observer) {
  OperatorModelSource model_source(scenario_.operator_model);
  OperatorSource& source =
      options_.operator_source != nullptr ? *options_.operator_source : model_source;
  source.reset();
  std::unique_ptr<MasterController> master_controller =
      options_.master_controller != nullptr
          ? std::make_unique<BorrowedMasterController>(*options_.master_controller)
          : make_master_controller(scenario_);
  std::unique_ptr<MasterPort> master_port =
      options_.master_port != nullptr ? std::make_unique<BorrowedMasterPort>(*options_.master_port)
                                      : make_master_port(scenario_);
  std::unique_ptr<SlavePort> slave_port =
      options_.slave_port != nullptr ? std::make_unique<BorrowedSlavePort>(*options_.slave_port)
                                     : make_slave_port(scenario_);
  MasterSite master(scenario_, source, std::move(master_controller), std::move(master_port),
                    {options_.idealized, kMasterStreamId});
  // The diagnostics only feed the trace rows: without an observer none are evaluated.
  SlaveSite slave(scenario_, make_controller(controller_, scenario_), std::move(slave_port),
                  {options_.idealized, kSlaveStreamId, observer != nullptr});
  MetricsAccumulator metrics(MetricsConfig::from_scenario(scenario_));
  MasterSiteEvents master_events;
  CountingSlaveEvents slave_events;
  DeadlineCounter deadline(kCommandDeadlineNs);

  const std::int64_t dt_ns = step_ns(scenario_);
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  const std::int64_t steps = std::llround(scenario_.simulation.duration_s / dt_s);

  std::array<SlaveState, kMaxSamplesPerTick> states_received;
  std::array<InboundSample<SlaveState>, kMaxSamplesPerTick> states_in;
  std::array<ForceCommand, kMaxSamplesPerTick> commands_received;
  std::array<InboundSample<ForceCommand>, kMaxSamplesPerTick> commands_in;

  // The safety path reads as the live ends' DDS readers do (late, reordered
  // copies included, refused by the validators); idealized, only what is
  // newer than the last sample read.
  const bool idealized = options_.idealized;
  auto receive = [idealized](auto& channel, std::int64_t now_ns, auto& out) -> std::size_t {
    if (!idealized) return channel.receive_all(now_ns, out);
    auto newest = channel.receive(now_ns);
    if (!newest) return 0;
    out[0] = *newest;
    return 1;
  };

  SimulationResult result;
  result.controller = controller_;
  result.safety.idealized = options_.idealized;
  if (observer != nullptr) observer->on_start(slave.system().diagnostic_specs());
  std::uint64_t deadline_misses = 0;
  std::int64_t k = 0;
  for (; k <= steps; ++k) {
    const std::int64_t now_ns = k * dt_ns;

    // Master: what arrived, the operator's command out.
    const std::size_t n_states = receive(*links_.backward, now_ns, states_received);
    for (std::size_t i = 0; i < n_states; ++i) states_in[i].sample = states_received[i];
    const MasterTick& m = master.tick(
        {now_ns, now_ns, std::span<const InboundSample<SlaveState>>(states_in.data(), n_states)},
        master_events);
    links_.forward->send(now_ns, m.command);

    // Slave: what arrived, the safety path, the state out.
    const std::size_t n_commands = receive(*links_.forward, now_ns, commands_received);
    for (std::size_t i = 0; i < n_commands; ++i) commands_in[i].sample = commands_received[i];
    CommandLinkStatus link;
    link.deadline_missed_total = deadline.update(now_ns, n_commands > 0);
    deadline_misses = link.deadline_missed_total;
    link.writer_alive = true;
    const SlaveTick& s = slave.tick(
        {now_ns, now_ns,
         std::span<const InboundSample<ForceCommand>>(commands_in.data(), n_commands), link},
        slave_events);
    links_.backward->send(now_ns, s.state);

    // The metrics see what the robot did; in FAULT that is the non-finite
    // output the site no longer reports, so the run is marked diverged.
    const SlaveOutput& out = s.fault ? s.raw_output : s.output;
    const double t_s = static_cast<double>(now_ns) * 1e-9;
    const PortEnergy master_energy = master.port().energy();
    const PortEnergy slave_energy = slave.port().energy();
    const double dissipated_j = master_energy.dissipated_j + slave_energy.dissipated_j;
    metrics.add({t_s, out.position_m, out.velocity_mps, out.measured_force_n, out.control_force_n,
                 out.control_force_dot_nps, out.desired.force_n,
                 m.displayed_position_m - m.seen.position_m, dissipated_j});
    if (observer != nullptr) {
      observer->on_row({t_s, out, s.applied, m.op, s.diagnostics, m.displayed.velocity_mps,
                        m.displayed_position_m, master_energy.observed_j, slave_energy.observed_j,
                        dissipated_j});
    }
    if (s.fault) break;     // diverged: nothing after it is meaningful
    if (k == steps) break;  // the last row is recorded, not integrated past
    if (s.state.status == SlaveStatus::kSafeHold) result.safety.safe_hold_s += dt_s;
    slave.advance(0, slave_events);
    master.advance(0);
  }
  result.steps = k;
  result.metrics = metrics.result();
  for (int r = 0; r < kRejectReasonCount; ++r) {
    result.safety.commands[r] = slave.validator().rejected(static_cast<RejectReason>(r));
    result.safety.states[r] = master.validator().rejected(static_cast<RejectReason>(r));
  }
  result.safety.safe_hold_entries = slave_events.safe_hold_entries;
  result.safety.deadline_misses = deadline_misses;
  return result;
}

}  // namespace ffteleop
