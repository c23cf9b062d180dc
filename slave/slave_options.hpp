// ffteleop-slave's command line.
#pragma once

#include "common/core/scenario/scenario.hpp"
#include "common/edge/cli/program_options.hpp"
#include "common/edge/cli/scenario_options.hpp"
#include "common/edge/record/recording.hpp"

namespace ffteleop {

struct SlaveOptions {
  Scenario scenario;
  std::string controller = "tuning";  // a name in the controller registry
  double duration_s = 0.0;            // 0: until SIGINT/SIGTERM
  LiveOptions live;

  bool parse(int argc, char** argv);  // false: --help/--version printed
  RecordingHeader header(int argc, char** argv) const;
};

}  // namespace ffteleop
