// `ffteleop export RECORDING... (--mcap FILE | --csv DIR)`: recordings of live
// runs into an MCAP file (Foxglove, the mcap tools) and/or CSV files, one per
// stream (docs/view.md "Export"; lab/export/recording_export.hpp).
#pragma once

namespace ffteleop {

// argv[0] is "export". Returns the exit status; throws on bad input (main
// turns that into one line on stderr).
int run_export_command(int argc, char** argv);

}  // namespace ffteleop
