#include "slave/slave_options.hpp"

#include "common/core/control/controller_registry.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/live/recording_header.hpp"

namespace ffteleop {

namespace po = boost::program_options;

bool SlaveOptions::parse(int argc, char** argv) {
  ScenarioOptions scenario_options;
  std::string controller_text = "tuning";
  po::options_description options(
      "Usage: ffteleop-slave [options]\n\n"
      "The robot side: reads ffteleop/command, runs the inner-loop controller and the\n"
      "simulated robot at the scenario's step (1 kHz), publishes ffteleop/state.\n"
      "Enters SAFE_HOLD when commands stop; returns to ACTIVE when they resume.\n\n"
      "Controllers (--controller NAME):\n" +
      controller_list_text() + "\nOptions");
  options.add_options()("controller", po::value(&controller_text)->default_value(controller_text),
                        (controller_registry().joined_names(" | ") + " (the " +
                         std::string(controller_registry().kind()) + "s registered in this build)")
                            .c_str())("duration", po::value(&duration_s)->default_value(duration_s),
                                      "stop after this many seconds (0: run until SIGINT/SIGTERM)");
  scenario_options.add_to(options);
  live.add_to(options, "slave.rec", "slave");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, options, "ffteleop-slave", vm)) return false;
  live.validate();
  if (controller_registry().find(controller_text) == nullptr) {
    throw po::error("--controller: " + controller_registry().unknown_name_message(controller_text));
  }
  if (duration_s < 0) throw po::error("--duration must be >= 0");
  controller = controller_text;
  scenario = scenario_options.resolve();
  return true;
}

RecordingHeader SlaveOptions::header(int argc, char** argv) const {
  return make_recording_header("slave", controller, scenario, argc, argv);
}

}  // namespace ffteleop
