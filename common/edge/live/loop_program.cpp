#include "common/edge/live/loop_program.hpp"

#include <boost/program_options/errors.hpp>
#include <exception>
#include <iostream>

#include "common/edge/config/scenario_io.hpp"

namespace ffteleop::live {

int program_main(const char* program, int argc, char** argv, int (*run)(int, char**)) {
  try {
    return run(argc, argv);
  } catch (const boost::program_options::error& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 2;
  } catch (const ConfigError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
}

LoopProgram::LoopProgram(std::string program, const rt::RtOptions& rt)
    : name_(std::move(program)), rt_(rt), notices_(name_) {
  rt::install_stop_signals();
  if (rt_.effective_dds_priority() > 0) {
    rt::RtOptions dds;
    dds.enabled = true;
    dds.priority = rt_.effective_dds_priority();
    dds.cpu = -1;
    for (const std::string& warning : rt::apply_rt_options(dds)) {
      std::cerr << name_ << ": warning: --rt-dds-priority: " << warning << "\n";
    }
  }
}

LoopProgram::~LoopProgram() { notices_.stop(); }

dds::Participant LoopProgram::participant(const LiveOptions& live, const std::string& name) const {
  return dds::Participant(
      {live.domain_id, live.dds_profiles, "", name.empty() ? name_ : name, live.network});
}

RecordingWriter LoopProgram::recording(const LiveOptions& live,
                                       const RecordingHeader& header) const {
  RecordingWriterOptions options;
  options.overwrite = live.overwrite_recording;
  return RecordingWriter(live.record_path, header, options);
}

void LoopProgram::enter_realtime() {
  if (realtime_) return;
  realtime_ = true;
  for (const std::string& warning : rt::apply_rt_options(rt_)) {
    std::cerr << name_ << ": warning: " << warning << "\n";
  }
}

}  // namespace ffteleop::live
