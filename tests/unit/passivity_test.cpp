// The passivity layers (docs/passivity.md): TDPA's energy bookkeeping, the
// wave channel's stored energy, and the classic results on the paper's
// scenario, offline (virtual time, constant delays and the netem engine).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "common/core/control/controller_registry.hpp"
#include "common/core/link/link_layers.hpp"
#include "common/core/link/peer_energy.hpp"
#include "common/core/link/tdpa.hpp"
#include "common/core/link/wave.hpp"
#include "common/core/model/operator_model_source.hpp"
#include "common/core/safety/safety_supervisor.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/core/site/slave_site.hpp"
#include "netem/engine/netem_links.hpp"
#include "netem/engine/schedule.hpp"

namespace ffteleop {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Rounding in sums of ~1e5 terms of ~1e-9 J.
constexpr double kEnergyEpsJ = 1e-12;
// The sweeps' divergence rule (lab/sweep/experiment.hpp: divergence_speed_mps).
constexpr double kDivergenceSpeedMps = 0.01;

Scenario with_round_trip(double round_trip_s) {
  Scenario s;
  s.link.forward_delay_s = round_trip_s / 2;
  s.link.backward_delay_s = round_trip_s / 2;
  return s;
}

// Per tick, the energy both ports of a layer have seen.
class EnergyProbe final : public TraceObserver {
 public:
  EnergyProbe(const MasterPort& master, const SlavePort& slave) : master_(master), slave_(slave) {}
  void on_row(const TraceRow&) override {
    const PortEnergy m = master_.energy();
    const PortEnergy s = slave_.energy();
    min_master_observed_j = std::min(min_master_observed_j, m.observed_j);
    min_slave_observed_j = std::min(min_slave_observed_j, s.observed_j);
    // What the channel holds: all that entered at either port minus all
    // that came out at either port.
    const double channel_j = (m.in_j + s.in_j) - (m.out_j + s.out_j);
    min_channel_j = std::min(min_channel_j, channel_j);
    EXPECT_GE(m.dissipated_j, last_dissipated_j_.first);
    EXPECT_GE(s.dissipated_j, last_dissipated_j_.second);
    last_dissipated_j_ = {m.dissipated_j, s.dissipated_j};
    if (m.correction != 0.0) ++master_corrections;
    if (s.correction != 0.0) ++slave_corrections;
    ++rows;
  }
  double min_master_observed_j = kInf;
  double min_slave_observed_j = kInf;
  double min_channel_j = kInf;
  long master_corrections = 0;
  long slave_corrections = 0;
  long rows = 0;

 private:
  const MasterPort& master_;
  const SlavePort& slave_;
  std::pair<double, double> last_dissipated_j_{0.0, 0.0};
};

struct TdpaRun {
  SimulationResult result;
  EnergyProbe probe;
  PortEnergy master;
  PortEnergy slave;
};

SimulationLinks impaired_links(const std::string& spec) {
  return netem::netem_links(netem::parse_impairment(spec), netem::parse_impairment(spec));
}

void run_with_ports(const Scenario& scenario, const std::string& controller, SimulationLinks links,
                    MasterPort& master, SlavePort& slave, EnergyProbe& probe,
                    SimulationResult& result) {
  SimulatorOptions options;
  options.master_port = &master;
  options.slave_port = &slave;
  Simulator sim(scenario, controller, std::move(links), options);
  result = sim.run(&probe);
}

// TDPA's observers never let either port's W fall below zero, nor the
// channel's energy, on the paper's link and on impaired ones.
void expect_tdpa_passive(const std::string& controller, const std::string& spec) {
  SCOPED_TRACE(controller + " over '" + spec + "'");
  const Scenario scenario = with_round_trip(0.2);
  TdpaMasterPort master(scenario.passivity.tdpa);
  TdpaSlavePort slave(scenario.passivity.tdpa);
  EnergyProbe probe(master, slave);
  SimulationResult result;
  SimulationLinks links =
      spec.empty() ? constant_delay_links(scenario) : impaired_links("delay 100ms " + spec);
  run_with_ports(scenario, controller, std::move(links), master, slave, probe, result);
  ASSERT_TRUE(result.metrics.finite);
  ASSERT_EQ(probe.rows, 60001);
  EXPECT_LT(result.safety.safe_hold_s, 1.0);  // the slave did run
  EXPECT_GE(probe.min_master_observed_j, -kEnergyEpsJ);
  EXPECT_GE(probe.min_slave_observed_j, -kEnergyEpsJ);
  EXPECT_GE(probe.min_channel_j, -kEnergyEpsJ);
  // The layer did something: energy went through and was burnt.
  EXPECT_GT(master.energy().in_j, 1e-6);
  EXPECT_GT(master.energy().dissipated_j + slave.energy().dissipated_j, 0.0);
  EXPECT_GT(probe.master_corrections + probe.slave_corrections, 0);
  std::printf(
      "[tdpa %s '%s'] W_min master %.3g J, slave %.3g J, channel %.3g J; "
      "dissipated %.4g J (master) %.4g J (slave); corrections %ld / %ld ticks\n",
      controller.c_str(), spec.c_str(), probe.min_master_observed_j, probe.min_slave_observed_j,
      probe.min_channel_j, master.energy().dissipated_j, slave.energy().dissipated_j,
      probe.master_corrections, probe.slave_corrections);
}

TEST(Tdpa, ObservedEnergyNeverNegativeOnThePaperScenario) {
  expect_tdpa_passive("direct", "");
  expect_tdpa_passive("tuning", "");
}

TEST(Tdpa, ObservedEnergyNeverNegativeUnderJitterLossReorderingAndDuplication) {
  // Jitter of a few ms reorders neighbouring samples (thousands refused as
  // old by the validators); more jitter keeps the slave in SAFE_HOLD, where
  // no energy flows at all. Duplicates never reach a port: a DDS reader
  // drops a repeated RTPS sequence number, and the netem channel does too.
  for (const std::string spec :
       {"2ms", "5ms", "loss 20%", "duplicate 20%", "3ms loss 10% duplicate 10%"}) {
    expect_tdpa_passive("direct", spec);
  }
  expect_tdpa_passive("tuning", "3ms loss 10% duplicate 10%");
}

PortTime at(double t_s) { return {t_s, 0.001}; }

ForceCommand command_with_energy(std::uint64_t stream, double force_n, double energy_j) {
  ForceCommand c;
  c.stream_id = stream;
  c.force_n = force_n;
  c.energy_in_j = energy_j;
  return c;
}

TEST(Tdpa, SlaveBurnsExactlyTheObservedExcessAndNothingOncePassive) {
  TdpaParams params;
  TdpaSlavePort port(params);
  const double dt = 0.001;
  // The master's first command pairs the ports (its count, 0, is the base);
  // the next reports 2e-9 J put in. The slave moves at 1 mm/s under 1 mN:
  // 1e-9 J out per tick, so two ticks pass untouched and the third would
  // overdraw by a full tick.
  ForceCommand received = command_with_energy(7, 0.001, 0.0);
  port.after_receive(received, at(0.0));
  received.energy_in_j = 2e-9;
  port.after_receive(received, at(0.0));
  ForceCommand late = command_with_energy(7, 0.001, 1e-9);  // reordered: changes nothing
  port.after_receive(late, at(0.0));
  const SlaveFlow flow{0.001, 0.0};
  for (int tick = 0; tick < 2; ++tick) {
    ForceCommand applied = received;
    port.deliver(applied, flow, at(dt * tick));
    EXPECT_EQ(applied.force_n, 0.001) << tick;  // within budget: untouched
    EXPECT_EQ(port.energy().correction, 0.0);
  }
  EXPECT_NEAR(port.energy().observed_j, 0.0, 1e-21);
  // Third tick: W would be −1e-9 J; the controller burns it all (F → 0),
  // and the dissipated counter grows by exactly that.
  ForceCommand applied = received;
  port.deliver(applied, flow, at(2 * dt));
  EXPECT_NEAR(applied.force_n, 0.0, 1e-18);
  EXPECT_EQ(applied.force_n, 0.001 + port.energy().correction);
  EXPECT_NEAR(port.energy().dissipated_j, 1e-9, 1e-21);
  EXPECT_NEAR(port.energy().observed_j, 0.0, 1e-21);
  // Half a tick's worth more arrives: half the output passes, half is burnt.
  received.energy_in_j = 2.5e-9;
  port.after_receive(received, at(3 * dt));
  applied = received;
  port.deliver(applied, flow, at(3 * dt));
  EXPECT_NEAR(applied.force_n, 0.0005, 1e-15);
  EXPECT_NEAR(port.energy().dissipated_j, 1.5e-9, 1e-21);
  // Passive again (a large budget): no correction is left over.
  received.energy_in_j = 1.0;
  port.after_receive(received, at(4 * dt));
  applied = received;
  port.deliver(applied, flow, at(4 * dt));
  EXPECT_EQ(applied.force_n, 0.001);
  EXPECT_EQ(port.energy().correction, 0.0);
  EXPECT_NEAR(port.energy().dissipated_j, 1.5e-9, 1e-21);
  // Energy flowing back (the slave pushes against the command) is the
  // slave's input, never corrected.
  applied = received;
  port.deliver(applied, SlaveFlow{-0.002, 0.0}, at(5 * dt));
  EXPECT_EQ(applied.force_n, 0.001);
  EXPECT_NEAR(port.energy().in_j, 0.001 * 0.002 * dt, 1e-21);
}

TEST(Tdpa, MasterCorrectsTheDisplayedFlowByExactlyTheExcess) {
  TdpaParams params;
  TdpaMasterPort port(params);
  const double dt = 0.001;
  SlaveState state;
  state.stream_id = 3;
  state.energy_in_j = 0.0;  // the slave has put nothing in
  port.after_receive(state, at(0.0));
  // The operator pushes +2 mN while the display shows −1 mm/s: the channel
  // would give 2e-9 J to the operator, and has nothing to give.
  OperatorPerception seen{0.0, -0.001, 0.0};
  port.display(seen, 0.002, at(0.0));
  EXPECT_NEAR(seen.velocity_mps, 0.0, 1e-18);  // v + β·Fh with β = r/(dt·Fh²)
  EXPECT_EQ(seen.velocity_mps, -0.001 + port.energy().correction);
  EXPECT_NEAR(port.energy().dissipated_j, 2e-9, 1e-21);
  EXPECT_NEAR(port.energy().out_j, 0.0, 1e-21);
  // Energy the operator puts in is counted as input and never corrected.
  seen = {0.0, 0.001, 0.0};
  port.display(seen, 0.002, at(dt));
  EXPECT_EQ(seen.velocity_mps, 0.001);
  EXPECT_NEAR(port.energy().in_j, 2e-9, 1e-21);
  ForceCommand sent;
  port.before_send(sent, at(dt));
  EXPECT_EQ(sent.energy_in_j, port.energy().in_j);
}

TEST(Tdpa, CapsAndFloorsAreHonouredAndShowAsNegativeEnergy) {
  TdpaParams params;
  params.max_effort_correction_n = 0.0002;  // a weak actuator
  TdpaSlavePort port(params);
  ForceCommand received = command_with_energy(1, 0.001, 0.0);
  port.after_receive(received, at(0.0));
  ForceCommand applied = received;
  port.deliver(applied, SlaveFlow{0.001, 0.0}, at(0.0));
  EXPECT_NEAR(applied.force_n, 0.0008, 1e-15);  // only the cap's 0.2 mN removed
  EXPECT_LT(port.energy().observed_j, -1e-10);  // the guarantee is weakened, visibly
  params.max_effort_correction_n = 1.0;
  params.min_flow_mps = 0.01;  // a floor above the flow: no correction at all
  TdpaSlavePort floored(params);
  floored.after_receive(received, at(0.0));
  applied = received;
  floored.deliver(applied, SlaveFlow{0.001, 0.0}, at(0.0));
  EXPECT_EQ(applied.force_n, 0.001);
  EXPECT_LT(floored.energy().observed_j, 0.0);
}

TEST(Tdpa, EnergyStepsComeFromThePortTimeNotAClock) {
  TdpaParams params;
  TdpaSlavePort a(params);
  TdpaSlavePort b(params);
  ForceCommand received = command_with_energy(1, 0.001, 0.0);
  a.after_receive(received, at(0.0));
  b.after_receive(received, at(0.0));
  received.energy_in_j = 1.0;
  a.after_receive(received, at(0.0));
  b.after_receive(received, at(0.0));
  ForceCommand ca = received;
  ForceCommand cb = received;
  a.deliver(ca, SlaveFlow{0.001, 0.0}, {0.0, 0.001});
  b.deliver(cb, SlaveFlow{0.001, 0.0}, {0.0, 0.002});
  EXPECT_DOUBLE_EQ(b.energy().out_j, 2.0 * a.energy().out_j);
  // And the slave site hands its port the scenario's step.
  Scenario s;
  s.simulation.step_s = 0.002;
  s.passivity.method = "tdpa";
  SlaveSite site(s, make_controller("direct", s), make_slave_port(s), {true, 1});
  SlaveSiteEvents events;
  std::array<InboundSample<ForceCommand>, 1> in{};
  in[0].sample = command_with_energy(9, 0.001, 0.0);
  in[0].sample.seq = 1;
  site.tick({0, 0, in, {}}, events);
  site.advance(0, events);
  site.mutable_system().mutable_state()[1] = 0.001;  // moving at 1 mm/s
  const double out_before_j = site.port().energy().out_j;
  in[0].sample.seq = 2;
  in[0].sample.energy_in_j = 1.0;
  site.tick({5'000'000'000, 5'000'000'000, in, {}}, events);  // 5 s later on the clock
  EXPECT_NEAR(site.port().energy().out_j - out_before_j, 0.001 * 0.001 * 0.002, 1e-18);
}

TEST(Tdpa, SiteAppliesThePortsCorrectionWithNoFilterBetween) {
  Scenario s;
  s.passivity.method = "tdpa";
  SlaveSite site(s, make_controller("tuning", s), make_slave_port(s), {false, 1});
  SlaveSiteEvents events;
  std::array<InboundSample<ForceCommand>, 1> in{};
  long corrected = 0;
  for (int k = 0; k < 3000; ++k) {
    // A master that reports almost no energy put in: the slave's port must
    // burn nearly everything the command would deliver.
    in[0].sample = command_with_energy(5, 0.004, 1e-9 * k);
    in[0].sample.seq = static_cast<std::uint64_t>(k + 1);
    const std::int64_t now = 1'000'000LL * k;
    const SlaveTick& t = site.tick({now, now, in, {}}, events);
    const ForceCommand held = SafetySupervisor::apply(t.channel_output, t.hold_factor);
    EXPECT_EQ(t.applied.force_n, held.force_n + site.port().energy().correction) << k;
    if (site.port().energy().correction != 0.0) ++corrected;
    site.advance(0, events);
  }
  EXPECT_GT(corrected, 100);
  EXPECT_GE(site.port().energy().observed_j, -kEnergyEpsJ);
}

TEST(PeerEnergy, KeepsTheLargestHeardAndStartsAgainWithANewStream) {
  PeerEnergy peer;
  EXPECT_EQ(peer.budget_j(0.0), 0.0);
  peer.receive(1, 1.0, 0.0);  // the pairing's base
  peer.receive(1, 3.0, 0.0);
  peer.receive(1, 2.0, 0.0);  // late
  peer.receive(1, 3.0, 0.0);  // duplicate
  EXPECT_EQ(peer.peer_in_j(), 2.0);
  EXPECT_EQ(peer.budget_j(0.5), 1.5);
  // A restarted peer: its count starts again, and so does what went out.
  peer.receive(2, 0.25, 0.5, 0.25);
  EXPECT_EQ(peer.peer_in_j(), 0.25);
  EXPECT_EQ(peer.budget_j(0.5), 0.25);
  EXPECT_EQ(peer.budget_j(0.75), 0.0);
}

// The wave channel with a constant delay, no filter and no guard: what the
// ports put in minus what they took out equals the energy of the waves in
// flight, ½∫(u² + v²) ≥ 0 (docs/passivity.md, "Wave variables").
class WaveProbe final : public TraceObserver {
 public:
  WaveProbe(const WaveMasterPort& m, const WaveSlavePort& s) : m_(m), s_(s) {}
  void on_row(const TraceRow&) override {
    const PortEnergy m = m_.energy();
    const PortEnergy s = s_.energy();
    const double stored_j = (m.in_j - m.out_j) - (s.out_j - s.in_j);
    min_stored_j = std::min(min_stored_j, stored_j);
    max_stored_j = std::max(max_stored_j, stored_j);
    // Each direction on its own: wave energy put out by the receiver beyond
    // what the sender has sent so far (created by the channel).
    const double forward_excess_j = s_.received_wave_energy_out_j() - m_.sent_wave_energy_j();
    const double backward_excess_j = m_.received_wave_energy_out_j() - s_.sent_wave_energy_j();
    max_excess_j = std::max({max_excess_j, forward_excess_j, backward_excess_j});
  }
  double min_stored_j = kInf;
  double max_stored_j = -kInf;
  double max_excess_j = -kInf;

 private:
  const WaveMasterPort& m_;
  const WaveSlavePort& s_;
};

// Idealized, so the effort the slave applies is the one the wave decodes
// (a hold factor below 1 is a termination that reflects, docs/passivity.md).
TEST(Wave, ConstantDelayChannelStoresNonNegativeEnergyBalancedByThePorts) {
  for (const std::string controller : {"direct", "tuning"}) {
    Scenario scenario = with_round_trip(0.2);
    scenario.passivity.wave.filter_cutoff_hz = 0.0;
    scenario.passivity.wave.guard = WaveGuard::kNone;
    WaveMasterPort master(scenario.passivity.wave);
    WaveSlavePort slave(scenario.passivity.wave);
    WaveProbe probe(master, slave);
    SimulatorOptions options;
    options.idealized = true;
    options.master_port = &master;
    options.slave_port = &slave;
    const SimulationResult r = Simulator(scenario, controller, options).run(&probe);
    ASSERT_TRUE(r.metrics.finite) << controller;
    EXPECT_GE(probe.min_stored_j, -kEnergyEpsJ) << controller;
    EXPECT_GT(probe.max_stored_j, 1e-9) << controller;  // waves did travel
    // The port powers balance the energy of the waves in flight: sent by
    // one end and not yet put out by the other, each direction.
    const PortEnergy m = master.energy();
    const PortEnergy s = slave.energy();
    const double stored_j = (m.in_j - m.out_j) - (s.out_j - s.in_j);
    const double in_flight_j = (master.sent_wave_energy_j() - slave.received_wave_energy_out_j()) +
                               (slave.sent_wave_energy_j() - master.received_wave_energy_out_j());
    EXPECT_GT(in_flight_j, 0.0) << controller;
    EXPECT_NEAR(stored_j, in_flight_j, 1e-9 * std::abs(in_flight_j) + kEnergyEpsJ) << controller;
    std::printf(
        "[wave %s] stored energy min %.3g J, max %.3g J; at the end %.6g J, waves in "
        "flight %.6g J\n",
        controller.c_str(), probe.min_stored_j, probe.max_stored_j, stored_j, in_flight_j);
  }
}

struct WaveRun {
  double min_stored_j = 0.0;
  double max_excess_j = 0.0;
  double guarded_j = 0.0;
  bool finite = false;
};

WaveRun run_wave(const std::string& controller, const std::string& spec, WaveGuard guard,
                 bool idealized, double filter_cutoff_hz) {
  Scenario scenario = with_round_trip(0.2);
  scenario.passivity.wave.guard = guard;
  scenario.passivity.wave.filter_cutoff_hz = filter_cutoff_hz;
  WaveMasterPort master(scenario.passivity.wave);
  WaveSlavePort slave(scenario.passivity.wave);
  WaveProbe probe(master, slave);
  SimulatorOptions options;
  options.idealized = idealized;
  options.master_port = &master;
  options.slave_port = &slave;
  const SimulationResult r =
      Simulator(scenario, controller, impaired_links("delay 100ms " + spec), options).run(&probe);
  return {probe.min_stored_j, probe.max_excess_j,
          master.energy().dissipated_j + slave.energy().dissipated_j, r.metrics.finite};
}

// Holding a wave over a lost sample, or a late one, puts out energy the
// sender never put in; the guard keeps each receiver within what was sent.
TEST(Wave, EnergyGuardKeepsTheChannelPassiveUnderJitterAndLoss) {
  for (const double cutoff_hz : {0.0, 2.0}) {
    for (const bool idealized : {false, true}) {
      for (const std::string spec : {"3ms", "loss 20%", "3ms loss 10%"}) {
        const WaveRun guarded = run_wave("direct", spec, WaveGuard::kEnergy, idealized, cutoff_hz);
        const WaveRun plain = run_wave("direct", spec, WaveGuard::kNone, idealized, cutoff_hz);
        ASSERT_TRUE(guarded.finite);
        const std::string where =
            spec + (idealized ? " idealized" : "") + " cutoff " + std::to_string(cutoff_hz);
        EXPECT_GE(guarded.min_stored_j, -kEnergyEpsJ) << where;
        EXPECT_LE(guarded.max_excess_j, kEnergyEpsJ) << where;
        if (cutoff_hz == 0.0) {
          // Unguarded and unfiltered, held waves do create energy here.
          EXPECT_GT(plain.max_excess_j, 1e-9) << where;
        }
        std::printf(
            "[wave '%s'%s, low-pass %g Hz] energy created by a direction at most: "
            "guarded %.3g J (withheld %.3g J), plain %.3g J; stored min %.3g / %.3g J\n",
            spec.c_str(), idealized ? " idealized" : "", cutoff_hz, guarded.max_excess_j,
            guarded.guarded_j, plain.max_excess_j, guarded.min_stored_j, plain.min_stored_j);
      }
    }
  }
}

Metrics run_layer(const std::string& controller, const std::string& method, double round_trip_s) {
  Scenario scenario = with_round_trip(round_trip_s);
  scenario.passivity.method = method;
  return Simulator(scenario, controller).run().metrics;
}

bool diverged(const Metrics& m) {
  return !m.finite || m.max_abs_velocity_mps > kDivergenceSpeedMps;
}

// The classic results (docs/passivity.md, "What the layers do here"): the
// delayed loop without a layer goes unstable; either layer keeps it bounded
// at a round trip twice as long as where it failed.
TEST(ClassicResults, DirectForceDivergesWithoutALayerAndStaysBoundedWithEither) {
  double first_unstable_s = 0.0;
  for (const double rtt : {0.1, 0.2, 0.3, 0.4, 0.5}) {
    if (diverged(run_layer("direct", "none", rtt))) {
      first_unstable_s = rtt;
      break;
    }
  }
  EXPECT_GT(first_unstable_s, 0.0) << "direct force stayed stable up to a 0.5 s round trip";
  std::printf("[classic] direct force, no layer: first diverges at a %.1f s round trip\n",
              first_unstable_s);
  for (const std::string method : {"tdpa", "wave"}) {
    const Metrics m = run_layer("direct", method, 1.0);
    EXPECT_TRUE(m.finite) << method;
    EXPECT_LT(m.max_abs_velocity_mps, kDivergenceSpeedMps) << method;
    std::printf("[classic] direct force, %s, 1 s round trip: max |xdot| %.3g m/s (limit %.3g)\n",
                method.c_str(), m.max_abs_velocity_mps, kDivergenceSpeedMps);
  }
}

// Each layer on the paper's scenario (0.2 s round trip), for the record.
TEST(ClassicResults, EachLayersEffectOnThePaperScenario) {
  std::printf("[paper 0.2 s] %-12s %-5s %8s %9s %8s %10s %9s %11s\n", "controller", "layer",
              "rise_s", "impact_mN", "TV_mN", "Fm-Fd_mN", "drift_mm", "dissip_uJ");
  for (const std::string controller : {"direct", "backstepping", "tuning"}) {
    for (const std::string method : {"none", "tdpa", "wave"}) {
      const Metrics m = run_layer(controller, method, 0.2);
      EXPECT_TRUE(m.finite) << controller << " " << method;
      EXPECT_FALSE(diverged(m)) << controller << " " << method;
      EXPECT_GE(m.dissipated_energy_j, 0.0);
      if (method == "none") {
        EXPECT_EQ(m.dissipated_energy_j, 0.0);
      } else if (method == "tdpa") {
        EXPECT_GT(m.dissipated_energy_j, 0.0);
      }
      ASSERT_TRUE(m.max_abs_position_drift_m.has_value());
      std::printf("[paper 0.2 s] %-12s %-5s %8.3f %9.3f %8.3f %10.4f %9.4f %11.4f\n",
                  controller.c_str(), method.c_str(), m.rise_time_s.value_or(NAN),
                  1e3 * m.impact_force_n.value_or(NAN), 1e3 * m.control_tv_n,
                  1e3 * m.force_error_rms_n, 1e3 * *m.max_abs_position_drift_m,
                  1e6 * m.dissipated_energy_j);
    }
  }
}

}  // namespace
}  // namespace ffteleop
