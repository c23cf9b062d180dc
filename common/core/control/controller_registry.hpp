// The registry of slave controllers (docs/controllers.md): the one table every
// command line (--controller), experiment file (controllers:), sweep, report,
// recording reader and the claim table take controller names from. The table
// itself is in controller_registry.cpp; adding a controller is its own files,
// its scenario section, its test and one entry there.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/control/controller.hpp"
#include "common/core/registry.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

struct ControllerEntry {
  std::string_view name;               // "tuning": on command lines, in files and outputs
  std::string_view description;        // one line, for help texts and reports
  std::string_view parameter_section;  // its section of the scenario, e.g. "backstepping"
  std::string_view paper_role;         // "A", "B", "C" in the paper's comparison, or ""
  std::unique_ptr<Controller> (*make)(const Scenario& scenario);
};

const Registry<ControllerEntry>& controller_registry();

// The controller registered as `name`; std::invalid_argument listing the
// registered ones if there is none.
std::unique_ptr<Controller> make_controller(std::string_view name, const Scenario& scenario);

// "all": every registered name in registry order; a registered name: itself;
// otherwise std::invalid_argument listing the registered ones (and "all").
std::vector<std::string> resolve_controller_names(std::string_view spec);

// "direct | backstepping | tuning | all", for help texts.
std::string controller_choices();

// One line per registered controller, for help texts:
// "  tuning        C: adaptive backstepping with ... [backstepping {...}]" (the
// scenario section of its parameters).
std::string controller_list_text();

// The registered controller that plays the paper's role ("A", "B", "C"), or nullptr.
const ControllerEntry* controller_for_role(std::string_view role);

}  // namespace ffteleop
