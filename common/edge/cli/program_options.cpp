#include "common/edge/cli/program_options.hpp"

#include <iostream>

#include "ffteleop/version.hpp"

namespace ffteleop {

namespace po = boost::program_options;

void LiveOptions::add_to(po::options_description& options, const std::string& default_record,
                         const std::string& role) {
  record_path = default_record;
  options.add_options()("domain", po::value(&domain_id)->default_value(domain_id), "DDS domain id")(
      "dds-profiles", po::value(&dds_profiles),
      "Fast DDS XML profiles file (default: deploy/dds/ffteleop_profiles.xml)")(
      "record", po::value(&record_path)->default_value(record_path),
      "recording file (length-delimited protobuf); every sample, step and event goes there; "
      "an existing file is refused unless --overwrite is given")(
      "overwrite", po::bool_switch(&overwrite_recording),
      "replace the --record file if it exists (symbolic links are refused either way)")(
      "rt", po::bool_switch(&rt.enabled),
      "SCHED_FIFO for the loop thread + mlockall (warns and goes on if not permitted)")(
      "rt-priority", po::value(&rt.priority)->default_value(rt.priority),
      "SCHED_FIFO priority with --rt")("cpu", po::value(&rt.cpu)->default_value(rt.cpu),
                                       "pin the loop thread to this CPU (-1: no pinning)")(
      "rt-dds-priority", po::value(&rt.dds_priority)->default_value(rt.dds_priority, "auto"),
      "with --rt: SCHED_FIFO priority of the DDS threads, on every CPU, below --rt-priority "
      "(auto: --rt-priority - 10; 0: normal scheduling)");
  network_cli_.add_to(options, role);
}

void LiveOptions::validate() {
  network = network_cli_.resolve();
  if (record_path.empty()) {
    throw po::error("--record: expected a file name (the recording is how a run is checked)");
  }
  if (const std::string e = rt.dds_priority_error(); !e.empty()) throw po::error(e);
}

bool parse_command_line(int argc, char** argv, const po::options_description& options,
                        const char* program, po::variables_map& vm) {
  po::options_description all(options);
  all.add_options()("help,h", "show this help")("version", "show the version");
  po::store(po::command_line_parser(argc, argv).options(all).run(), vm);
  if (vm.count("help")) {
    std::cout << all << "\n";
    return false;
  }
  if (vm.count("version")) {
    std::cout << program << " " << kVersion << "\n";
    return false;
  }
  po::notify(vm);
  return true;
}

}  // namespace ffteleop
