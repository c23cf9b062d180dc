// ffteleop-slave's command line.
#pragma once

#include "common/cli/program_options.hpp"
#include "common/cli/scenario_options.hpp"
#include "common/control/controller.hpp"
#include "common/record/recording.hpp"
#include "common/scenario/scenario.hpp"

namespace ffteleop {

struct SlaveOptions {
  Scenario scenario;
  ControllerKind controller = ControllerKind::kTuning;
  double duration_s = 0.0;  // 0: until SIGINT/SIGTERM
  LiveOptions live;

  bool parse(int argc, char** argv);  // false: --help/--version printed
  RecordingHeader header(int argc, char** argv) const;
};

}  // namespace ffteleop
