// `ffteleop run`: the live experiment on localhost. Starts ffteleop-slave and
// ffteleop-master as separate processes, waits for the scenario to end,
// collects their recordings and writes the live report next to the offline one.
#pragma once

namespace ffteleop {

int run_run_command(int argc, char** argv);

}  // namespace ffteleop
