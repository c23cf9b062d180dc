// ffteleop-slave's command line.
#pragma once

#include "common/edge/cli/program_options.hpp"
#include "common/edge/cli/scenario_options.hpp"
#include "common/core/control/controller.hpp"
#include "common/edge/record/recording.hpp"
#include "common/core/scenario/scenario.hpp"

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
