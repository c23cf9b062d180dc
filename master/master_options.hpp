// ffteleop-master's command line.
#pragma once

#include <chrono>

#include "common/edge/cli/program_options.hpp"
#include "common/edge/record/recording.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

struct MasterOptions {
  Scenario scenario;
  double duration_s = 0.0;  // operator run time; default: scenario + forward delay + 0.5 s
  std::chrono::milliseconds wait_for_slave{10000};
  LiveOptions live;

  bool parse(int argc, char** argv);  // false: --help/--version printed
  RecordingHeader header(int argc, char** argv) const;
};

}  // namespace ffteleop
