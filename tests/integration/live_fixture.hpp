// What the live multi-process tests share: a scratch directory per test (kept
// when the test fails, as evidence), recordings read while they are written,
// and the check that no process the test started outlived it.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "common/record/recording_reader.hpp"
#include "common/scenario/scenario_io.hpp"

namespace ffteleop::testing {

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
    if (!HasFailure()) std::filesystem::remove_all(dir_);  // keep the evidence of a failure
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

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
