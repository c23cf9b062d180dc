// `ffteleop sweep EXPERIMENT_FILE`: every point of an experiment, offline in
// parallel or live one after another, resumable; results, figures, report.
#pragma once

namespace ffteleop {

int run_sweep_command(int argc, char** argv);

}  // namespace ffteleop
