#include "common/core/control/controller_registry.hpp"

#include <algorithm>
#include <stdexcept>

#include "common/core/control/backstepping.hpp"
#include "common/core/control/direct_force.hpp"

namespace ffteleop {

namespace {

// The registered controllers, in the order `all` runs them and reports list them.
const ControllerEntry kControllers[] = {
    {"direct", "direct force, Fc = Ks·Fh(t − T) (eq. 3)", "direct", "A",
     [](const Scenario& s) -> std::unique_ptr<Controller> {
       return std::make_unique<DirectForceController>(s.direct, s.actuator);
     }},
    {"backstepping", "adaptive backstepping, no tuning functions", "backstepping", "B",
     [](const Scenario& s) -> std::unique_ptr<Controller> {
       return std::make_unique<BacksteppingController>(s.backstepping, s.actuator,
                                                       UpdateLaw::kOverParameterized);
     }},
    {"tuning", "adaptive backstepping with tuning functions", "backstepping", "C",
     [](const Scenario& s) -> std::unique_ptr<Controller> {
       return std::make_unique<BacksteppingController>(s.backstepping, s.actuator,
                                                       UpdateLaw::kTuningFunctions);
     }},
};

constexpr Registry<ControllerEntry> kRegistry("controller", kControllers);

}  // namespace

const Registry<ControllerEntry>& controller_registry() { return kRegistry; }

std::unique_ptr<Controller> make_controller(std::string_view name, const Scenario& scenario) {
  return kRegistry.at(name).make(scenario);
}

std::vector<std::string> resolve_controller_names(std::string_view spec) {
  if (spec == "all") return kRegistry.names();
  if (kRegistry.find(spec) != nullptr) return {std::string(spec)};
  throw std::invalid_argument("unknown " + std::string(kRegistry.kind()) + " '" +
                              std::string(spec) + "' (registered: " + kRegistry.joined_names() +
                              "; or all)");
}

std::string controller_choices() { return kRegistry.joined_names(" | ") + " | all"; }

std::string controller_list_text() {
  std::size_t width = 0;
  for (const ControllerEntry& e : kRegistry.entries()) width = std::max(width, e.name.size());
  std::string out;
  for (const ControllerEntry& e : kRegistry.entries()) {
    out += "  " + std::string(e.name) + std::string(width + 2 - e.name.size(), ' ') +
           (e.paper_role.empty() ? "" : std::string(e.paper_role) + ": ") +
           std::string(e.description) + " [" + std::string(e.parameter_section) + " {...}]\n";
  }
  return out;
}

const ControllerEntry* controller_for_role(std::string_view role) {
  for (const ControllerEntry& e : kRegistry.entries()) {
    if (e.paper_role == role) return &e;
  }
  return nullptr;
}

}  // namespace ffteleop
