#include "common/core/control/controller_factory.hpp"

#include "common/core/control/backstepping.hpp"
#include "common/core/control/direct_force.hpp"

namespace ffteleop {

std::string_view controller_name(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kDirect:
      return "direct";
    case ControllerKind::kBackstepping:
      return "backstepping";
    case ControllerKind::kTuning:
      return "tuning";
  }
  return "unknown";
}

std::optional<ControllerKind> parse_controller_name(std::string_view name) {
  for (ControllerKind kind :
       {ControllerKind::kDirect, ControllerKind::kBackstepping, ControllerKind::kTuning}) {
    if (name == controller_name(kind)) return kind;
  }
  return std::nullopt;
}

std::unique_ptr<Controller> make_controller(ControllerKind kind, const Scenario& scenario) {
  switch (kind) {
    case ControllerKind::kDirect:
      return std::make_unique<DirectForceController>(scenario.direct, scenario.actuator);
    case ControllerKind::kBackstepping:
      return std::make_unique<BacksteppingController>(scenario.backstepping, scenario.actuator,
                                                      UpdateLaw::kOverParameterized);
    case ControllerKind::kTuning:
      return std::make_unique<BacksteppingController>(scenario.backstepping, scenario.actuator,
                                                      UpdateLaw::kTuningFunctions);
  }
  return nullptr;
}

}  // namespace ffteleop
