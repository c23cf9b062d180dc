#include "master/master_options.hpp"

#include "common/edge/cli/scenario_options.hpp"
#include "common/edge/live/recording_header.hpp"

namespace ffteleop {

namespace po = boost::program_options;

bool MasterOptions::parse(int argc, char** argv) {
  ScenarioOptions scenario_options;
  int wait_ms = static_cast<int>(wait_for_slave.count());
  po::options_description options(
      "Usage: ffteleop-master [options]\n\n"
      "The operator side: runs the operator model on the received (delayed) slave state\n"
      "at the scenario's step (1 kHz) and publishes ffteleop/command. Starts once a slave\n"
      "is matched; stops after --duration.\n\nOptions");
  options.add_options()(
      "duration", po::value(&duration_s),
      "operator run time in seconds (default: the scenario's duration + forward delay + 0.5 s, "
      "so the slave is driven to the scenario's end)")(
      "wait-for-slave-ms", po::value(&wait_ms)->default_value(wait_ms),
      "how long to wait for a slave to match before giving up");
  scenario_options.add_to(options);
  live.add_to(options, "master.rec", "master");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, options, "ffteleop-master", vm)) return false;
  live.validate();
  scenario = scenario_options.resolve();
  if (!vm.count("duration")) {
    duration_s = scenario.simulation.duration_s + scenario.link.forward_delay_s + 0.5;
  }
  if (duration_s <= 0) throw po::error("--duration must be > 0");
  if (wait_ms <= 0) throw po::error("--wait-for-slave-ms must be > 0");
  wait_for_slave = std::chrono::milliseconds(wait_ms);
  return true;
}

RecordingHeader MasterOptions::header(int argc, char** argv) const {
  return make_recording_header("master", "", scenario, argc, argv);
}

}  // namespace ffteleop
