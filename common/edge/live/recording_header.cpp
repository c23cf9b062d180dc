#include "common/edge/live/recording_header.hpp"

#include "common/core/control/controller_registry.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {

RecordingHeader make_recording_header(std::string_view role, std::string_view controller,
                                      const Scenario& scenario, int argc, char** argv) {
  RecordingHeader header = this_process_header();
  header.role = role;
  header.controller = controller;
  header.scenario_text = to_text(scenario);
  header.loop_period_ns = step_ns(scenario);
  // A registered slave controller names its diagnostics once, here.
  if (controller_registry().find(controller) != nullptr) {
    const std::unique_ptr<Controller> c = make_controller(controller, scenario);
    for (const DiagnosticSpec& d : c->diagnostic_specs()) {
      header.diagnostic_names.emplace_back(d.name);
      header.diagnostic_units.emplace_back(d.unit);
    }
  }
  for (int i = 0; i < argc; ++i) {
    if (i > 0) header.command_line += ' ';
    header.command_line += argv[i];
    header.argv.emplace_back(argv[i]);
  }
  return header;
}

}  // namespace ffteleop
