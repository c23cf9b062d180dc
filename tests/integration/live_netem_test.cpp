// The live system through ffteleop-netem (issue #4): master and slave on two
// DDS domains, every sample through the relay, compared with the offline
// simulator on the same impairments. Every child is killed and reaped by
// ChildProcess even when a check fails.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "lab/analysis/recording_analysis.hpp"
#include "lab/live/link_impairments.hpp"
#include "tests/dds/test_domain.hpp"
#include "tests/integration/live_fixture.hpp"
#include "tests/support/child_process.hpp"

namespace ffteleop {
namespace {

using std::chrono::milliseconds;
using testing::ChildProcess;

struct LiveResult {
  RunAnalysis analysis;
  std::vector<Recording> recordings;  // master, slave
  std::string netem_stats;            // its --stats-json
};

constexpr double kPaperTestDuration_s = 30.0;

class LiveNetemTest : public testing::LiveFixture {
 protected:
  LiveNetemTest() : LiveFixture("ffteleop_netem_") {}

  // Slave, netem and master as three processes (--rt: see live_test.cpp);
  // returns once the master has finished and the others stopped cleanly.
  LiveResult run(const std::string& controller, const std::string& forward,
                 const std::string& backward, const std::vector<std::string>& sets,
                 double master_duration_s) {
    const std::string m = std::to_string(master_domain_.id());
    const std::string s = std::to_string(slave_domain_.id());
    std::vector<std::string> slave_args = {
        FFTELEOP_SLAVE, "--rt", "--controller", controller,
        "--domain",     s,      "--record",     path(controller + "-slave.rec")};
    std::vector<std::string> master_args = {FFTELEOP_MASTER, "--rt",
                                            "--domain",      m,
                                            "--record",      path(controller + "-master.rec"),
                                            "--duration",    std::to_string(master_duration_s)};
    for (const std::string& set : sets) {
      for (auto* args : {&slave_args, &master_args}) {
        args->push_back("--set");
        args->push_back(set);
      }
    }
    const std::string stats = path(controller + "-netem.json");
    ChildProcess slave(slave_args, path(controller + "-slave.log"));
    ChildProcess netem(
        {FFTELEOP_NETEM, "--rt", "--master-domain", m, "--slave-domain", s, "--forward", forward,
         "--backward", backward, "--stats-json", stats, "--wait-for-slave-ms", "30000"},
        path(controller + "-netem.log"));
    ChildProcess master(master_args, path(controller + "-master.log"));
    const auto budget = milliseconds(static_cast<long>(master_duration_s * 1000) + 40000);
    EXPECT_EQ(master.wait(budget), 0) << master.log() << netem.log();
    netem.signal(SIGTERM);
    slave.signal(SIGTERM);
    EXPECT_EQ(netem.wait(milliseconds(5000)), 0) << netem.log();
    EXPECT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();

    LiveResult r;
    r.recordings.push_back(read_recording(path(controller + "-master.rec")));
    r.recordings.push_back(read_recording(path(controller + "-slave.rec")));
    r.analysis = analyze_run({&r.recordings[0], &r.recordings[1]});
    std::ifstream in(stats);
    r.netem_stats.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return r;
  }

  dds::testing::TestDomain master_domain_;
  dds::testing::TestDomain slave_domain_;
};

void expect_near(const char* what, const std::optional<double>& live,
                 const std::optional<double>& offline, double rel) {
  ASSERT_TRUE(live && offline) << what;
  EXPECT_NEAR(*live, *offline, rel * std::abs(*offline))
      << what << " live " << *live << " offline " << *offline;
}

double mean_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double sum = 0;
  for (double x : v) sum += (x - m) * (x - m);
  return std::sqrt(sum / static_cast<double>(v.size() - 1));
}

// The paper experiment: 0.1 s each way through netem, 0.2 s round trip. Its
// first 30 s (kPaperTestDuration): rise, puncture, impact and the contact
// force all happen by then; the full 60 s is the main job's (README), and
// three controllers at 60 s would cost CI 1.5 min more.
TEST_F(LiveNetemTest, PaperScenarioThroughNetemMatchesTheOfflineSimulatorWithTheSameDelays) {
  Scenario scenario = scenario_;
  scenario.simulation.duration_s = kPaperTestDuration_s;
  const std::string duration = "simulation.duration_s=" + std::to_string(kPaperTestDuration_s);
  const LinkImpairments link = link_impairments(scenario, "delay 100ms", "delay 100ms");
  for (const std::string controller : {"direct", "backstepping", "tuning"}) {
    SCOPED_TRACE(controller);
    const LiveResult r =
        run(controller, "delay 100ms", "delay 100ms", {duration}, kPaperTestDuration_s + 0.6);
    ASSERT_TRUE(r.analysis.metrics.has_value());
    const Metrics& live = *r.analysis.metrics;
    const Metrics offline =
        Simulator(scenario, controller, offline_links(scenario, link)).run().metrics;
    // The zero-delay test's tolerances (live_test.cpp), but for the impact
    // force: with a 0.2 s round trip it depends on sub-millisecond timing.
    // Live, each hop adds ~0.2 ms of transport and up to a period of loop
    // phase; offline, 'delay 100500us' each way instead of 100ms already moves
    // B's and C's impact force from 10.65 to 10.26 mN (-3.7 %), and a CI run
    // measured C at -5.5 %. 10 %.
    expect_near("rise_time_s", live.rise_time_s, offline.rise_time_s, 0.10);
    expect_near("puncture_overshoot_mps", live.puncture_overshoot_mps,
                offline.puncture_overshoot_mps, 0.05);
    expect_near("impact_force_n", live.impact_force_n, offline.impact_force_n, 0.10);
    expect_near("peak_contact_force_n", live.peak_contact_force_n, offline.peak_contact_force_n,
                0.05);
    expect_near("control_tv_n", live.control_tv_n, offline.control_tv_n, 0.25);
    expect_near("max_abs_fc_dot_nps", live.max_abs_fc_dot_nps, offline.max_abs_fc_dot_nps, 0.10);

    const RunAnalysis& a = r.analysis;
    ASSERT_TRUE(a.forward_delay && a.backward_delay && a.round_trip);
    EXPECT_GT(a.forward_delay->count, 27000u);
    EXPECT_NEAR(a.forward_delay->p50_ms, 100.0, 1.0);
    EXPECT_NEAR(a.backward_delay->p50_ms, 100.0, 1.0);
    EXPECT_NEAR(a.round_trip->p50_ms, 200.0, 2.0);
    EXPECT_NE(r.netem_stats.find("\"dropped\": 0,"), std::string::npos) << r.netem_stats;
    std::cout << controller << ": one-way p50 " << a.forward_delay->p50_ms << " / "
              << a.backward_delay->p50_ms << " ms, RTT p50 " << a.round_trip->p50_ms
              << " ms; netem " << r.netem_stats;
  }
}

// Jitter (normal, 10 ms) and 5 % loss each way: the slave, which acts on the
// newest seq and holds only when no newer command came for its timeout, stays
// ACTIVE; the measured delays follow the spec.
//
// The timeout is set for the inter-arrival of *newer* commands, not of
// samples: netem reorders under jitter (as Linux does), so only ~17 % of the
// commands are the newest when they arrive, and the gaps between those are
// p50 4.8 ms, p99 22 ms, max 38 ms over 200 s (N(100 ms, 10 ms) delays, 5 %
// loss, simulated with numpy). The default 20 ms would hold on every p99 gap;
// 50 ms keeps a margin over the worst. For the same reason the resume run
// may hold gaps of up to 40 ms (the default 5 ms is a clean link's).
TEST_F(LiveNetemTest, JitterAndLossKeepTheSlaveActiveAndTheDelaysFollowTheSpec) {
  const std::string spec = "delay 100ms 10ms distribution normal loss 5%";
  const LiveResult r = run(
      "tuning", spec, spec,
      {"simulation.duration_s=20", "safety.command_timeout_s=0.05", "safety.resume_max_gap_s=0.04"},
      20.6);
  const Recording& slave = r.recordings[1];
  bool active = false;
  std::size_t held_after_active = 0;
  for (const SlaveStepEntry& s : slave.slave_steps) {
    if (s.status == SlaveStatus::kActive) active = true;
    if (active && s.stamp_ns < slave.slave_steps.back().stamp_ns - 1'000'000'000 &&
        s.status != SlaveStatus::kActive) {
      ++held_after_active;  // the last second is the master's end, not the link
    }
  }
  EXPECT_TRUE(active);
  EXPECT_EQ(held_after_active, 0u) << "steps not ACTIVE after the first ACTIVE";
  // Reordered samples never move the applied command back in time.
  std::size_t went_back = 0;
  for (std::size_t k = 1; k < slave.slave_steps.size(); ++k) {
    went_back += slave.slave_steps[k].applied.seq < slave.slave_steps[k - 1].applied.seq;
  }
  EXPECT_EQ(went_back, 0u) << "steps whose applied command is older than the step before's";

  // Every command the slave took, accepted or stale (reordered by jitter).
  const std::vector<double> forward = forward_delays_ms(slave);
  const std::vector<double> backward = backward_delays_ms(r.recordings[0]);
  ASSERT_GT(forward.size(), 10000u);
  ASSERT_GT(backward.size(), 10000u);
  for (const std::vector<double>* d : {&forward, &backward}) {
    // Normal(100 ms, 10 ms) plus ~0.1 ms of transport. A KEEP_LAST 1 reader
    // polled every period keeps the last arrival of each period, which
    // barely biases the delays it sees.
    EXPECT_NEAR(mean_of(*d), 100.0, 1.0);
    EXPECT_NEAR(std_of(*d), 10.0, 1.5);
    EXPECT_NEAR(delay_stats(*d).p50_ms, 100.0, 1.0);
  }
  // The relay's own count: 5 % of the samples dropped in each direction.
  for (const char* direction : {"\"forward\"", "\"backward\""}) {
    const std::size_t at = r.netem_stats.find(direction);
    ASSERT_NE(at, std::string::npos) << r.netem_stats;
    const double samples =
        std::stod(r.netem_stats.substr(r.netem_stats.find("\"samples\": ", at) + 11));
    const double dropped =
        std::stod(r.netem_stats.substr(r.netem_stats.find("\"dropped\": ", at) + 11));
    EXPECT_NEAR(dropped / samples, 0.05, 0.01) << direction << " " << r.netem_stats;
  }
  std::cout << "forward mean " << mean_of(forward) << " ms std " << std_of(forward)
            << " ms; backward mean " << mean_of(backward) << " ms std " << std_of(backward)
            << " ms; netem " << r.netem_stats;
}

}  // namespace
}  // namespace ffteleop
