#include "common/core/master/master_controller.hpp"

#include <array>

namespace ffteleop {
namespace {

std::unique_ptr<MasterController> make_none(const Scenario&) {
  return std::make_unique<PassthroughMasterController>();
}

constexpr std::array<MasterControllerEntry, 1> kControllers = {{
    {"none", "no master controller: the operator's force and the state pass unchanged", &make_none},
}};

constexpr Registry<MasterControllerEntry> kRegistry("master controller", kControllers);

}  // namespace

const Registry<MasterControllerEntry>& master_controllers() { return kRegistry; }

std::unique_ptr<MasterController> make_master_controller(const Scenario& scenario) {
  return master_controllers().at(scenario.master.controller).make(scenario);
}

}  // namespace ffteleop
