// Builds any of the three controllers from a scenario.
#pragma once

#include <memory>

#include "common/core/control/controller.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

std::unique_ptr<Controller> make_controller(ControllerKind kind, const Scenario& scenario);

}  // namespace ffteleop
