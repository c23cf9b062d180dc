#include "lab/commands/export_command.hpp"

#include <algorithm>
#include <boost/program_options.hpp>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "lab/export/recording_export.hpp"

namespace ffteleop {

namespace po = boost::program_options;

namespace {

struct ExportOptions {
  std::vector<std::string> paths;
  std::string mcap;
  std::string csv;
};

// nullopt after --help.
std::optional<ExportOptions> parse_options(int argc, char** argv) {
  ExportOptions o;
  po::options_description options(
      "Usage: ffteleop export RECORDING... (--mcap FILE | --csv DIR) [--help]\n\n"
      "Writes the recordings of live runs (master and/or slave) as an MCAP file, for Foxglove\n"
      "and the mcap tools, and/or as CSV files (both options may be given). One channel per\n"
      "stream and recording: /<role>/header, command_sent, command_received, state_sent,\n"
      "state_received, slave_step, event (<role>-<file stem> when several recordings share a\n"
      "role), protobuf messages of idl/recording.proto; log time = the recording host's own\n"
      "stamp (reception stamp for received samples), publish time = the sample's stamp.\n"
      "CSV: DIR/<role>_<stream>.csv, one row per record, one column per field. A recording cut\n"
      "short by a crash is exported up to its last complete record, with a warning.\n"
      "Prints every channel's message count.\n\nOptions");
  options.add_options()("help,h", "show this help")(
      "mcap", po::value(&o.mcap)->value_name("FILE"),
      "write one MCAP file (written as FILE.tmp, renamed when complete)")(
      "csv", po::value(&o.csv)->value_name("DIR"),
      "write DIR/<role>_<stream>.csv (DIR is created if needed)");
  po::options_description hidden;
  hidden.add_options()("recording", po::value(&o.paths));
  po::options_description all;
  all.add(options).add(hidden);
  po::positional_options_description positional;
  positional.add("recording", -1);

  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return std::nullopt;
  }
  po::notify(vm);
  if (o.paths.empty()) throw po::error("no recordings given (try 'ffteleop export --help')");
  if (o.mcap.empty() && o.csv.empty()) {
    throw po::error("no output chosen: give --mcap FILE and/or --csv DIR");
  }
  return o;
}

void print(const ExportSummary& s, const char* kind) {
  std::uint64_t total = 0;
  std::size_t width = 0;
  for (const ExportChannel& c : s.channels) width = std::max(width, c.name.size());
  for (const ExportChannel& c : s.channels) {
    std::printf("  %-*s %llu\n", static_cast<int>(width), c.name.c_str(),
                static_cast<unsigned long long>(c.messages));
    total += c.messages;
  }
  if (s.bytes > 0) {
    std::printf("%s: %s (%llu %s, %llu bytes)\n", kind, s.output.c_str(),
                static_cast<unsigned long long>(total),
                std::string(kind) == "mcap" ? "messages" : "rows",
                static_cast<unsigned long long>(s.bytes));
  } else {
    std::printf("%s: %s (%llu rows)\n", kind, s.output.c_str(),
                static_cast<unsigned long long>(total));
  }
  std::fflush(stdout);
}

void warn(const ExportSummary& s) {
  for (const std::string& w : s.warnings) std::cerr << "ffteleop export: warning: " << w << "\n";
}

}  // namespace

int run_export_command(int argc, char** argv) {
  const std::optional<ExportOptions> o = parse_options(argc, argv);
  if (!o) return 0;  // --help
  bool warned = false;
  if (!o->mcap.empty()) {
    const ExportSummary s = export_mcap(o->paths, o->mcap);
    warn(s);
    warned = true;
    print(s, "mcap");
  }
  if (!o->csv.empty()) {
    const ExportSummary s = export_csv(o->paths, o->csv);
    if (!warned) warn(s);  // the same recordings, the same diagnosis
    print(s, "csv");
  }
  return 0;
}

}  // namespace ffteleop
