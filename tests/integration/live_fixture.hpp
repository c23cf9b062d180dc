// What the live multi-process tests share: a scratch directory per test (kept
// when the test fails, as evidence), recordings read while they are written,
// and the check that no process the test started outlived it.
//
// The scratch directory is under ::testing::TempDir(), which is $TEST_TMPDIR
// when set: ctest runs each case through tests/support/rerun_on_stall.sh,
// which gives every attempt a fresh one and, when a case fails, looks in its
// recordings for stalls of the 1 kHz loops to decide whether to run it once
// more (docs/testing.md). A pause the test causes on purpose (SIGSTOP of a
// process) is no such evidence: note it with note_injected_pause().
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "tests/support/stall_evidence.hpp"

namespace ffteleop::testing {

// Time between two slave steps on the supervisor's clock (monotonic), which
// the ramps follow; the wall-clock stamps differ from it by the clock reads.
inline double supervisor_dt_s(const SlaveStepEntry& previous, const SlaveStepEntry& step) {
  const bool monotonic = previous.monotonic_ns != 0 && step.monotonic_ns != 0;
  return static_cast<double>(monotonic ? step.monotonic_ns - previous.monotonic_ns
                                       : step.stamp_ns - previous.stamp_ns) *
         1e-9;
}

// The hold factor between two slave steps follows its ramps (docs/reliability.md,
// "Safe hold"), except at an activation whose whole step is at most
// safety.max_activation_step_n, where it may go to 1 at once.
inline bool hold_factor_follows_ramps(const SlaveStepEntry& previous, const SlaveStepEntry& step,
                                      const SafetyParams& safety) {
  const double dt_s = supervisor_dt_s(previous, step);
  const bool activation_step =
      previous.status != SlaveStatus::kActive && step.status == SlaveStatus::kActive &&
      step.hold_factor == 1.0 &&
      std::abs(step.applied.force_n) * (1.0 - previous.hold_factor) <= safety.max_activation_step_n;
  return (activation_step ||
          step.hold_factor <= previous.hold_factor + dt_s / safety.resume_ramp_s + 1e-9) &&
         step.hold_factor >= previous.hold_factor - dt_s / safety.hold_ramp_s - 1e-9;
}

class LiveFixture : public ::testing::Test {
 protected:
  explicit LiveFixture(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (prefix_ + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) {
      std::filesystem::remove_all(dir_);
    } else {
      std::cout << "recordings and logs of this failure are kept in " << dir_.string() << "\n";
    }
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Notes that the test itself paused the process recording to `rec` (in this
  // test's directory) from `from_ns` to `to_ns` (CLOCK_REALTIME): a stall of
  // that recording overlapping it is the fault under test, not evidence of a
  // slow machine, so stall_evidence does not count it.
  void note_injected_pause(const std::string& rec, std::int64_t from_ns, std::int64_t to_ns,
                           const std::string& what) const {
    std::ofstream(dir_ / std::string(ffteleop::testing::kInjectedPausesFile), std::ios::app)
        << ffteleop::testing::format_injected_pause({rec, from_ns, to_ns, what}) << "\n";
  }

  // A recording being written may not exist or hold its header yet.
  std::optional<Recording> try_read(const std::string& rec) const {
    try {
      return read_recording(path(rec));
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  // Status of the newest slave step recorded so far.
  std::optional<SlaveStatus> latest_status(const std::string& rec) const {
    const std::optional<Recording> r = try_read(rec);
    if (!r || r->slave_steps.empty()) return std::nullopt;
    return r->slave_steps.back().status;
  }

  // PIDs of live processes whose command line names this test's directory:
  // every child is given a path in it, so any survivor shows up here.
  std::vector<int> processes_left_behind() const {
    std::vector<int> pids;
    for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream in(entry.path() / "cmdline");
      const std::string cmdline((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
      std::ifstream stat_in(entry.path() / "stat");
      std::string stat_line;
      std::getline(stat_in, stat_line);
      const bool zombie = stat_line.find(") Z ") != std::string::npos;
      if (!zombie && cmdline.find(dir_.string()) != std::string::npos) {
        pids.push_back(std::stoi(name));
      }
    }
    return pids;
  }

  std::filesystem::path dir_;
  const Scenario scenario_ = preset_scenario("paper");

 private:
  std::string prefix_;
};

}  // namespace ffteleop::testing
