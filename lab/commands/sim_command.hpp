// `ffteleop sim`: the offline, deterministic simulator and the reproduction report.
#pragma once

namespace ffteleop {

int run_sim_command(int argc, char** argv);

}  // namespace ffteleop
