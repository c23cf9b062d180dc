// ffteleop-master's command line.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "common/core/model/external_device_source.hpp"
#include "common/core/model/force_profile_source.hpp"
#include "common/core/scenario/scenario.hpp"
#include "common/edge/cli/program_options.hpp"
#include "common/edge/record/recording.hpp"

namespace ffteleop {

// Where Fh comes from (docs/operator-sources.md): --operator model|profile:FILE|device.
enum class OperatorKind { kModel, kProfile, kDevice };

struct MasterOptions {
  Scenario scenario;
  double duration_s = 0.0;  // operator run time; default: scenario + forward delay + 0.5 s
  std::chrono::milliseconds wait_for_slave{10000};
  LiveOptions live;
  OperatorKind operator_kind = OperatorKind::kModel;
  std::string operator_spec = "model";      // as given
  std::string profile_path;                 // profile:FILE
  std::vector<ForceProfileSample> profile;  // read from profile_path by parse()

  bool parse(int argc, char** argv);  // false: --help/--version printed
  RecordingHeader header(int argc, char** argv) const;
};

// The source --operator names, built for `options.scenario`. `device` points
// into `source` for --operator device (the loop pushes the device's samples
// into it), else is null. Throws ConfigError for a profile beyond the
// scenario's safety limits (the slave would refuse its commands).
struct OperatorSourceSet {
  std::unique_ptr<OperatorSource> source;
  ExternalDeviceSource* device = nullptr;
  std::string warning;  // non-empty: a profile's spline overshoots its samples by > 1 %
};
OperatorSourceSet make_operator_source(const MasterOptions& options);

}  // namespace ffteleop
