// The passivity layers live (docs/passivity.md): TDPA and wave variables on
// master and slave as separate processes, every sample through ffteleop-netem
// (0.1 s each way), compared with the offline simulator on the same
// impairments with the tolerances of live_netem_test.cpp. The layers' fields
// travel on the wire (ForceCommand/SlaveState energy_in_j, wave_sqrt_w;
// docs/passivity.md, "Energy on the wire"): the recordings show them as the
// receivers decoded them, and the slave's port energy per step. Every child
// is killed and reaped by ChildProcess even when a check fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "lab/analysis/recording_analysis.hpp"
#include "lab/live/link_impairments.hpp"
#include "netem/engine/netem_links.hpp"
#include "netem/engine/schedule.hpp"
#include "netem/engine/trace_replay.hpp"
#include "tests/dds/test_domain.hpp"
#include "tests/integration/live_fixture.hpp"
#include "tests/support/child_process.hpp"

namespace ffteleop {
namespace {

using std::chrono::milliseconds;
using testing::ChildProcess;

// As live_netem_test.cpp's paper test: rise, puncture, impact and the contact
// force all happen within the first 30 s.
constexpr double kDuration_s = 30.0;
constexpr const char* kDelay = "delay 100ms";

struct Case {
  const char* passivity;
  const char* controller;
};

// Names the case in gtest's and ctest's output (not the struct's bytes).
void PrintTo(const Case& c, std::ostream* out) { *out << c.passivity << " " << c.controller; }

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(info.param.passivity) + "_" + info.param.controller;
}

struct LiveResult {
  RunAnalysis analysis;
  std::vector<Recording> recordings;  // master, slave
  std::string netem_stats;
};

class LivePassivityTest : public testing::LiveFixture, public ::testing::WithParamInterface<Case> {
 protected:
  LivePassivityTest() : LiveFixture("ffteleop_passivity_") {}

  // Slave, netem and master as in live_netem_test.cpp, both ends given the
  // same --passivity (docs/interfaces.md).
  LiveResult run(const Case& c) {
    const std::string m = std::to_string(master_domain_.id());
    const std::string s = std::to_string(slave_domain_.id());
    const std::string duration = "simulation.duration_s=" + std::to_string(kDuration_s);
    const std::vector<std::string> common = {"--passivity", c.passivity, "--set", duration};
    std::vector<std::string> slave_args = {FFTELEOP_SLAVE, "--rt",           "--controller",
                                           c.controller,   "--domain",       s,
                                           "--record",     path("slave.rec")};
    std::vector<std::string> master_args = {FFTELEOP_MASTER, "--rt",
                                            "--domain",      m,
                                            "--record",      path("master.rec"),
                                            "--duration",    std::to_string(kDuration_s + 0.6)};
    slave_args.insert(slave_args.end(), common.begin(), common.end());
    master_args.insert(master_args.end(), common.begin(), common.end());
    const std::string stats = path("netem.json");
    ChildProcess slave(slave_args, path("slave.log"));
    ChildProcess netem(
        {FFTELEOP_NETEM, "--rt", "--master-domain", m, "--slave-domain", s, "--forward", kDelay,
         "--backward", kDelay, "--stats-json", stats, "--wait-for-slave-ms", "30000"},
        path("netem.log"));
    ChildProcess master(master_args, path("master.log"));
    const auto budget = milliseconds(static_cast<long>(kDuration_s * 1000) + 40000);
    EXPECT_EQ(master.wait(budget), 0) << master.log() << netem.log();
    netem.signal(SIGTERM);
    slave.signal(SIGTERM);
    EXPECT_EQ(netem.wait(milliseconds(5000)), 0) << netem.log();
    EXPECT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();

    LiveResult r;
    r.recordings.push_back(read_recording(path("master.rec")));
    r.recordings.push_back(read_recording(path("slave.rec")));
    r.analysis = analyze_run({&r.recordings[0], &r.recordings[1]});
    std::ifstream in(stats);
    r.netem_stats.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return r;
  }

  dds::testing::TestDomain master_domain_;
  dds::testing::TestDomain slave_domain_;
};

// live_netem_test.cpp's comparison; a metric the offline run does not reach
// (no rise, no settling) must not be reached live either.
void expect_near(const char* what, const std::optional<double>& live,
                 const std::optional<double>& offline, double rel) {
  if (!offline) {
    EXPECT_FALSE(live) << what << ": live " << *live << ", offline none";
    return;
  }
  ASSERT_TRUE(live) << what << ": live none, offline " << *offline;
  EXPECT_NEAR(*live, *offline, rel * std::abs(*offline))
      << what << " live " << *live << " offline " << *offline;
}

std::string relative(const std::optional<double>& live, const std::optional<double>& offline) {
  if (!live || !offline) return std::string(live ? "live only" : offline ? "offline only" : "none");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g vs %.4g (%+.1f %%)", *live, *offline,
                *offline != 0.0 ? 100.0 * (*live - *offline) / std::abs(*offline) : 0.0);
  return buf;
}

// The energy a stream's samples carry, in seq order: never decreasing
// (docs/passivity.md, "Energy on the wire"). Returns the number of
// decreases; `last` gets the final value.
template <typename Sample>
std::size_t energy_decreases(std::vector<const Sample*> samples, double& last) {
  std::sort(samples.begin(), samples.end(), [](const Sample* a, const Sample* b) {
    return a->stream_id != b->stream_id ? a->stream_id < b->stream_id : a->seq < b->seq;
  });
  std::size_t decreases = 0;
  last = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (samples[i]->stream_id == samples[i - 1]->stream_id &&
        samples[i]->energy_in_j < samples[i - 1]->energy_in_j) {
      ++decreases;
    }
  }
  if (!samples.empty()) last = samples.back()->energy_in_j;
  return decreases;
}

// The link the live run actually had, as netem trace files (netem/README.md,
// "Trace files"): for every sample sent, in order, its delay from the
// sender's stamp to the tick that took it, or lost if the receiver never
// took it (KEEP_LAST 1 keeps the newer of two released within one period).
// Replayed offline, each end receives on the same ticks as live, so a layer
// whose output follows the arrivals (TDPA's budget-limited ticks,
// docs/passivity.md) is compared with an offline run of the same arrivals.
template <typename Sent, typename Received>
std::string arrival_trace(const std::vector<Sent>& sent, const std::vector<Received>& received,
                          auto sample_of, std::size_t& taken) {
  std::map<std::uint64_t, std::int64_t> reception_by_seq;
  for (const Received& r : received) {
    reception_by_seq.emplace(sample_of(r).seq, r.reception_stamp_ns);
  }
  std::string csv = "delay_ns,lost\n";
  taken = 0;
  for (const Sent& e : sent) {
    const auto it = reception_by_seq.find(sample_of(e).seq);
    if (it == reception_by_seq.end()) {
      csv += ",1\n";
      continue;
    }
    csv += std::to_string(std::max<std::int64_t>(0, it->second - sample_of(e).stamp_ns)) + ",0\n";
    ++taken;
  }
  return csv;
}

SimulationLinks replayed_links(const Recording& master, const Recording& slave,
                               const std::string& dir) {
  std::size_t commands_taken = 0;
  std::size_t states_taken = 0;
  const std::string forward = arrival_trace(
      master.commands_sent, slave.commands_received,
      [](const auto& e) -> const ForceCommand& { return e.command; }, commands_taken);
  const std::string backward = arrival_trace(
      slave.states_sent, master.states_received,
      [](const auto& e) -> const SlaveState& { return e.state; }, states_taken);
  // The seqs matched (a wrong key would find none); samples sent before the
  // other end was up or after it stopped are lost in the trace as they were live.
  EXPECT_GT(commands_taken, master.commands_sent.size() / 2);
  EXPECT_GT(states_taken, slave.states_sent.size() / 2);
  std::ofstream(dir + "/forward-trace.csv") << forward;
  std::ofstream(dir + "/backward-trace.csv") << backward;
  netem::Schedule f = netem::parse_impairment("trace " + dir + "/forward-trace.csv");
  netem::Schedule b = netem::parse_impairment("trace " + dir + "/backward-trace.csv");
  netem::load_traces(f);
  netem::load_traces(b);
  return netem::netem_links(f, b);
}

TEST_P(LivePassivityTest, PaperScenarioThroughNetemMatchesTheOfflineSimulator) {
  const Case c = GetParam();
  Scenario scenario = scenario_;
  scenario.simulation.duration_s = kDuration_s;
  scenario.passivity.method = c.passivity;
  const LinkImpairments link = link_impairments(scenario, kDelay, kDelay);
  const auto started = std::chrono::steady_clock::now();
  const LiveResult r = run(c);
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const Recording& master = r.recordings[0];
  const Recording& slave = r.recordings[1];
  ASSERT_TRUE(r.analysis.scenario.has_value());
  ASSERT_EQ(r.analysis.scenario->passivity.method, c.passivity) << "the slave's recorded scenario";
  ASSERT_EQ(recording_scenario(master).passivity.method, c.passivity)
      << "the master's recorded scenario";

  // The metrics, with live_netem_test.cpp's tolerances (see there why each).
  ASSERT_TRUE(r.analysis.metrics.has_value());
  const Metrics& live = *r.analysis.metrics;
  // Offline on the arrivals the live run had (replayed_links); and, for the
  // report, on the nominal link.
  const Metrics offline =
      Simulator(scenario, c.controller, replayed_links(master, slave, path("."))).run().metrics;
  const Metrics nominal =
      Simulator(scenario, c.controller, offline_links(scenario, link)).run().metrics;
  expect_near("rise_time_s", live.rise_time_s, offline.rise_time_s, 0.10);
  expect_near("puncture_overshoot_mps", live.puncture_overshoot_mps, offline.puncture_overshoot_mps,
              0.05);
  expect_near("impact_force_n", live.impact_force_n, offline.impact_force_n, 0.10);
  expect_near("peak_contact_force_n", live.peak_contact_force_n, offline.peak_contact_force_n,
              0.05);
  // TDPA's budget-limited ticks let through the energy heard that tick, so
  // its control force follows the arrivals: live a tick now and then gets no
  // command (netem released two within one slave period) and the next the
  // energy of two. With the direct controller, which passes that chattering
  // command straight on, the statistics of the chatter itself (control TV,
  // peak |Fc'|) follow the arrivals within the tick as well: replayed to the
  // tick, the offline TV came within -20 % to +4.7 % of the live one in seven
  // runs (0.06-0.99 N live, 0.053 N on the nominal link) and the peak |Fc'|
  // once 19 % off. For that case they are reported, not compared; the
  // trajectory metrics above are (docs/passivity.md, "Uneven arrivals").
  const bool chatter = std::string(c.passivity) == "tdpa" && std::string(c.controller) == "direct";
  std::printf(
      "%s %s: control TV live %.4g N, offline on the live arrivals %.4g N, on the nominal link "
      "%.4g N; max |Fc'| live %.4g, offline %.4g N/s%s\n",
      c.passivity, c.controller, live.control_tv_n, offline.control_tv_n, nominal.control_tv_n,
      live.max_abs_fc_dot_nps, offline.max_abs_fc_dot_nps, chatter ? " (reported only)" : "");
  if (!chatter) {
    expect_near("control_tv_n", live.control_tv_n, offline.control_tv_n, 0.25);
    expect_near("max_abs_fc_dot_nps", live.max_abs_fc_dot_nps, offline.max_abs_fc_dot_nps, 0.10);
  }
  EXPECT_TRUE(live.finite);
  EXPECT_FALSE(live.max_abs_position_drift_m) << "the master records no displayed position";

  // The fields as the receivers decoded them from the wire.
  std::vector<const ForceCommand*> commands;
  std::size_t commands_with_wave = 0;
  for (const ReceivedCommandEntry& e : slave.commands_received) {
    EXPECT_TRUE(e.accepted) << reject_reason_name(e.reject_reason);
    commands.push_back(&e.command);
    commands_with_wave += e.command.wave_sqrt_w != 0.0;
  }
  std::vector<const SlaveState*> states;
  std::size_t states_with_wave = 0;
  for (const ReceivedStateEntry& e : master.states_received) {
    EXPECT_TRUE(e.accepted) << reject_reason_name(e.reject_reason);
    states.push_back(&e.state);
    states_with_wave += e.state.wave_sqrt_w != 0.0;
  }
  // Enough samples to judge the fields by: of ~30,600 sent each way, those
  // sent before the other end was up and those a KEEP_LAST 1 reader replaced
  // (netem released two within one period: 0.4-12 % measured) are not taken.
  ASSERT_GT(commands.size(), 20000u);
  ASSERT_GT(states.size(), 20000u);
  double command_energy_j = 0.0, state_energy_j = 0.0;
  EXPECT_EQ(energy_decreases(commands, command_energy_j), 0u) << "commands' energy_in_j";
  EXPECT_EQ(energy_decreases(states, state_energy_j), 0u) << "states' energy_in_j";
  EXPECT_GT(command_energy_j, 0.0);
  EXPECT_GT(state_energy_j, 0.0);
  const bool wave = std::string(c.passivity) == "wave";
  if (wave) {
    EXPECT_GT(commands_with_wave, commands.size() / 2);
    EXPECT_GT(states_with_wave, states.size() / 2);
  } else {
    EXPECT_EQ(commands_with_wave, 0u);
    EXPECT_EQ(states_with_wave, 0u);
  }
  // Relayed bit for bit: each received command's fields are the sent ones.
  std::map<std::uint64_t, const ForceCommand*> sent;
  for (const SentCommandEntry& e : master.commands_sent) sent[e.command.seq] = &e.command;
  std::size_t differ = 0;
  for (const ForceCommand* received : commands) {
    const auto it = sent.find(received->seq);
    ASSERT_NE(it, sent.end()) << "received seq " << received->seq << " was never sent";
    differ += it->second->energy_in_j != received->energy_in_j ||
              it->second->wave_sqrt_w != received->wave_sqrt_w;
  }
  EXPECT_EQ(differ, 0u) << "received commands whose passivity fields differ from the sent ones";
  std::map<std::uint64_t, const SlaveState*> states_sent;
  for (const SentStateEntry& e : slave.states_sent) states_sent[e.state.seq] = &e.state;
  differ = 0;
  for (const SlaveState* received : states) {
    const auto it = states_sent.find(received->seq);
    ASSERT_NE(it, states_sent.end()) << "received state seq " << received->seq;
    differ += it->second->energy_in_j != received->energy_in_j ||
              it->second->wave_sqrt_w != received->wave_sqrt_w;
  }
  EXPECT_EQ(differ, 0u) << "received states whose passivity fields differ from the sent ones";

  // The slave's port energy per step: the dissipated energy never decreases.
  ASSERT_FALSE(slave.slave_steps.empty());
  double dissipated_j = 0.0, in_j = 0.0;
  std::size_t dissipated_decreases = 0;
  for (const SlaveStepEntry& s : slave.slave_steps) {
    EXPECT_GE(s.port_energy.dissipated_j, 0.0);
    dissipated_decreases += s.port_energy.dissipated_j < dissipated_j;
    dissipated_j = s.port_energy.dissipated_j;
    in_j = s.port_energy.in_j;
  }
  EXPECT_EQ(dissipated_decreases, 0u);
  EXPECT_GT(in_j, 0.0) << "the slave's port put no energy into the channel";
  EXPECT_NE(r.netem_stats.find("\"dropped\": 0,"), std::string::npos) << r.netem_stats;

  std::cout << c.passivity << " " << c.controller << " (" << run_s << " s):"
            << " rise " << relative(live.rise_time_s, offline.rise_time_s) << "; overshoot "
            << relative(live.puncture_overshoot_mps, offline.puncture_overshoot_mps) << "; impact "
            << relative(live.impact_force_n, offline.impact_force_n) << "; peak contact "
            << relative(live.peak_contact_force_n, offline.peak_contact_force_n) << "; TV "
            << relative(live.control_tv_n, offline.control_tv_n) << "; max |Fc'| "
            << relative(live.max_abs_fc_dot_nps, offline.max_abs_fc_dot_nps) << "; force error rms "
            << relative(live.force_error_rms_n, offline.force_error_rms_n)
            << "; dissipated (live: slave port only) "
            << relative(live.dissipated_energy_j, offline.dissipated_energy_j)
            << "; energy on the wire: commands " << command_energy_j << " J, states "
            << state_energy_j << " J; slave port in " << in_j << " J, dissipated " << dissipated_j
            << " J\n";
}

INSTANTIATE_TEST_SUITE_P(Layers, LivePassivityTest,
                         ::testing::Values(Case{"tdpa", "direct"}, Case{"tdpa", "tuning"},
                                           Case{"wave", "direct"}, Case{"wave", "tuning"}),
                         case_name);

}  // namespace
}  // namespace ffteleop
