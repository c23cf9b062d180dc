// Builds any of the three controllers from a scenario.
#pragma once

#include <memory>

#include "common/control/controller.hpp"
#include "common/scenario/scenario.hpp"

namespace ffteleop {

std::unique_ptr<Controller> make_controller(ControllerKind kind, const Scenario& scenario);

}  // namespace ffteleop
