// Options every live program shares: DDS domain and profiles, recording, --rt.
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include "common/edge/cli/network_cli.hpp"
#include "common/edge/rt/realtime.hpp"

namespace ffteleop {

struct LiveOptions {
  int domain_id = 0;
  std::string dds_profiles;  // empty: the installed/source default
  std::string record_path;   // never empty (validate())
  // --overwrite: replace an existing --record file. Off, the recording
  // refuses one (RecordingWriterOptions::overwrite).
  bool overwrite_recording = false;
  rt::RtOptions rt;
  dds::NetworkOptions network;  // set by validate()

  // `role`: "master" or "slave" (the default --identity).
  void add_to(boost::program_options::options_description& options,
              const std::string& default_record, const std::string& role);
  // After notify(); throws boost::program_options::error on a value add_to()
  // cannot check.
  void validate();

 private:
  NetworkCli network_cli_;
};

// Parses argv into vm with the given options; prints help and returns false
// for --help/--version. Throws boost::program_options::error on bad input.
bool parse_command_line(int argc, char** argv,
                        const boost::program_options::options_description& options,
                        const char* program, boost::program_options::variables_map& vm);

}  // namespace ffteleop
