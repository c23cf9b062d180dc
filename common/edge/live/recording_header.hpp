// The header every live recording starts with.
#pragma once

#include <string_view>

#include "common/core/scenario/scenario.hpp"
#include "common/edge/record/recording.hpp"

namespace ffteleop {

RecordingHeader make_recording_header(std::string_view role, std::string_view controller,
                                      const Scenario& scenario, int argc, char** argv);

}  // namespace ffteleop
