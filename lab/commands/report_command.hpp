// `ffteleop report RECORDING... [--out DIR] [--json] [--plot]`: the offline
// outputs (trace CSV, metrics, figures) and the link's measured delays from
// the recordings of a live run.
#pragma once

namespace ffteleop {

// argv[0] is "report". Returns the exit status; throws on bad input (main
// turns that into one line on stderr).
int run_report_command(int argc, char** argv);

}  // namespace ffteleop
