// `ffteleop tune FILE`: NLopt searches an experiment's scenario parameters
// for the best objective (docs/tuning.md).
#pragma once

namespace ffteleop {

int run_tune_command(int argc, char** argv);

}  // namespace ffteleop
