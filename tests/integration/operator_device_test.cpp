// Live: an external haptic device drives the master (docs/operator-sources.md).
// ffteleop-standin-device publishes a scripted force (a ramp, then a sine) on
// ffteleop/operator_force at 1 kHz; ffteleop-master --operator device turns it
// into commands; a real ffteleop-slave applies them. The slave's recording
// must show the device's forces as the applied commands, and once the device
// stops, the master must command zero within the stale timeout
// (safety.command_timeout_s). And a force profile (--operator profile:FILE)
// is applied as its spline and held at its last value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/edge/record/recording_reader.hpp"
#include "tests/dds/test_domain.hpp"
#include "tests/integration/live_fixture.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/standin_script.hpp"

namespace ffteleop {
namespace {

using std::chrono::milliseconds;
using testing::ChildProcess;

struct DeviceSample {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  double force_n = 0.0;
};

std::vector<DeviceSample> read_device_log(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<DeviceSample> out;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    DeviceSample s;
    char comma = 0;
    fields >> s.seq >> comma >> s.stamp_ns >> comma >> s.force_n;
    out.push_back(s);
  }
  return out;
}

class OperatorDeviceTest : public testing::LiveFixture {
 protected:
  OperatorDeviceTest() : LiveFixture("ffteleop_operator_device_") {}
  dds::testing::TestDomain domain_;
};

TEST_F(OperatorDeviceTest, TheDevicesForceIsAppliedAndADeviceThatStopsLeavesZero) {
  const std::string d = std::to_string(domain_.id());
  const testing::StandinScript script;  // the defaults: 0 -> 2 mN in 1 s, then ± 1 mN at 2 Hz
  const double device_s = 3.0;
  ChildProcess slave({FFTELEOP_SLAVE, "--rt", "--controller", "tuning", "--domain", d, "--record",
                      path("slave.rec")},
                     path("slave.log"));
  ChildProcess device({FFTELEOP_STANDIN_DEVICE, "--domain", d, "--duration",
                       std::to_string(device_s), "--log", path("device.csv")},
                      path("device.log"));
  ChildProcess master({FFTELEOP_MASTER, "--rt", "--domain", d, "--record", path("master.rec"),
                       "--duration", "5", "--operator", "device"},
                      path("master.log"));
  ASSERT_EQ(master.wait(milliseconds(40000)), 0) << master.log();
  ASSERT_EQ(device.wait(milliseconds(5000)), 0) << device.log();
  slave.signal(SIGTERM);
  ASSERT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();

  const std::vector<DeviceSample> sent = read_device_log(path("device.csv"));
  ASSERT_GT(sent.size(), static_cast<std::size_t>(0.9 * device_s * 1000)) << device.log();
  // The device's own log follows the script (its t is from its first sample).
  double peak = 0.0;
  for (const DeviceSample& s : sent) peak = std::max(peak, s.force_n);
  EXPECT_NEAR(peak, script.ramp_to_n + script.amplitude_n, 0.02 * script.amplitude_n);

  // 1. Every command the slave applied at full hold factor carries a force the
  //    device sent, bit for bit (the master forwards the newest sample; on
  //    loopback its age is about a tick).
  const Recording slave_rec = read_recording(path("slave.rec"));
  std::size_t applied = 0, matched = 0, nonzero = 0;
  double worst_age_s = 0.0;
  std::vector<double> ages_s;
  std::ostringstream unmatched;  // the first few, for the failure message
  int unmatched_shown = 0;
  for (const SlaveStepEntry& step : slave_rec.slave_steps) {
    if (step.status != SlaveStatus::kActive || step.hold_factor != 1.0 || step.applied.seq == 0) {
      continue;
    }
    ++applied;
    if (step.applied.force_n == 0.0) continue;  // before the first or after the last sample
    ++nonzero;
    const std::int64_t cmd_ns = step.applied.stamp_ns;
    // A device sample with that force, sampled at most 50 ms before the
    // command's stamp or 5 ms after it: the master reads its clock at the
    // start of the tick and takes the device's samples after, so the newest
    // may be stamped a little later than the command.
    bool found = false;
    for (auto it = sent.rbegin(); it != sent.rend() && !found; ++it) {
      const double age_s = static_cast<double>(cmd_ns - it->stamp_ns) * 1e-9;
      if (age_s < -0.005) continue;
      if (age_s > 0.05) break;
      if (it->force_n == step.applied.force_n) {
        found = true;
        ++matched;
        worst_age_s = std::max(worst_age_s, age_s);
        ages_s.push_back(age_s);
      }
    }
    if (!found && unmatched_shown++ < 5) {
      unmatched.precision(17);
      unmatched << " [command seq " << step.applied.seq << " stamp " << cmd_ns << " force "
                << step.applied.force_n << "]";
    }
  }
  std::sort(ages_s.begin(), ages_s.end());
  const double median_age_s = ages_s.empty() ? 0.0 : ages_s[ages_s.size() / 2];
  // The oldest matches are the master's last commands before it declared the
  // device stale (the newest sample held for up to the timeout).
  std::cout << "slave steps applied " << applied << ", with a device force " << nonzero
            << ", matched to a device sample " << matched << "; sample age at the command: median "
            << median_age_s * 1e3 << " ms, max " << worst_age_s * 1e3 << " ms\n";
  ASSERT_GT(nonzero, static_cast<std::size_t>(0.8 * device_s * 1000));
  EXPECT_EQ(matched, nonzero) << "unmatched:" << unmatched.str();

  // 2. The device stopped: every command stamped later than its last sample
  //    + the stale timeout + 10 ms (a tick, DDS latency and scheduling on a
  //    loaded 2-core machine) is zero, with zero derivatives.
  const Recording master_rec = read_recording(path("master.rec"));
  const std::int64_t last_ns = sent.back().stamp_ns;
  const double timeout_s = scenario_.safety.command_timeout_s;
  std::int64_t first_zero_ns = 0;
  std::size_t after = 0;
  for (const SentCommandEntry& c : master_rec.commands_sent) {
    if (c.command.stamp_ns <= last_ns) continue;
    if (first_zero_ns == 0 && c.command.force_n == 0.0) first_zero_ns = c.command.stamp_ns;
    if (static_cast<double>(c.command.stamp_ns - last_ns) * 1e-9 > timeout_s + 0.010) {
      ++after;
      ASSERT_EQ(c.command.force_n, 0.0) << c.command.seq;
      ASSERT_EQ(c.command.force_dot_nps, 0.0);
      ASSERT_EQ(c.command.force_ddot_nps2, 0.0);
    }
  }
  ASSERT_GT(first_zero_ns, 0);
  EXPECT_GT(after, 1000u);  // the master ran on for about 2 s after the device stopped
  const double zero_after_s = static_cast<double>(first_zero_ns - last_ns) * 1e-9;
  std::cout << "first zero command " << zero_after_s * 1e3 << " ms after the device's last sample"
            << " (stale timeout " << timeout_s * 1e3 << " ms)\n";
  EXPECT_LE(zero_after_s, timeout_s + 0.010);
  bool stale_event = false;
  for (const EventEntry& e : master_rec.events) {
    stale_event = stale_event || (e.kind == EventKind::kInfo &&
                                  e.detail == "operator device stale: zero force commanded");
  }
  EXPECT_TRUE(stale_event);
  EXPECT_TRUE(processes_left_behind().empty());
}

// --operator profile:FILE live: a smoothstep 0 -> 2 mN over 1 s, sampled
// every 10 ms (the clamped spline reproduces it exactly, so no overshoot),
// starting 0.2 s into the run and held after 1.2 s.
TEST_F(OperatorDeviceTest, AProfileIsAppliedAndHeldAtItsLastValue) {
  const std::string d = std::to_string(domain_.id());
  const double peak_n = 0.002;
  {
    std::ofstream csv(path("profile.csv"));
    csv << "# smoothstep\nt_s,force_n\n";
    csv.precision(17);
    for (int i = 0; i <= 100; ++i) {
      const double u = i / 100.0;
      csv << 0.2 + u << "," << peak_n * (3 * u * u - 2 * u * u * u) << "\n";
    }
  }
  ChildProcess slave({FFTELEOP_SLAVE, "--rt", "--controller", "tuning", "--domain", d, "--record",
                      path("slave.rec")},
                     path("slave.log"));
  ChildProcess master({FFTELEOP_MASTER, "--rt", "--domain", d, "--record", path("master.rec"),
                       "--duration", "2", "--operator", "profile:" + path("profile.csv")},
                      path("master.log"));
  ASSERT_EQ(master.wait(milliseconds(30000)), 0) << master.log();
  slave.signal(SIGTERM);
  ASSERT_EQ(slave.wait(milliseconds(5000)), 0) << slave.log();

  const Recording master_rec = read_recording(path("master.rec"));
  ASSERT_GT(master_rec.commands_sent.size(), 1900u);
  double previous = 0.0;
  for (const SentCommandEntry& c : master_rec.commands_sent) {
    ASSERT_GE(c.command.force_n, previous - 1e-15) << c.command.seq;  // rises, never back
    ASSERT_LE(c.command.force_n, peak_n + 1e-15) << c.command.seq;
    ASSERT_GE(c.command.force_dot_nps, -1e-12) << c.command.seq;
    ASSERT_LE(c.command.force_dot_nps, 1.5 * peak_n + 1e-12) << c.command.seq;  // smoothstep's peak
    previous = c.command.force_n;
  }
  EXPECT_EQ(master_rec.commands_sent.front().command.force_n, 0.0);
  EXPECT_EQ(master_rec.commands_sent.back().command.force_n, peak_n);  // held
  EXPECT_EQ(master_rec.commands_sent.back().command.force_dot_nps, 0.0);
  // ... and the slave applied them.
  const Recording slave_rec = read_recording(path("slave.rec"));
  std::size_t held = 0;
  for (const SlaveStepEntry& step : slave_rec.slave_steps) {
    if (step.status == SlaveStatus::kActive && step.hold_factor == 1.0 &&
        step.applied.force_n == peak_n) {
      ++held;
    }
  }
  EXPECT_GT(held, 500u);  // the last 0.8 s of the run, less the link and start-up
  EXPECT_TRUE(processes_left_behind().empty());
}

}  // namespace
}  // namespace ffteleop
