// The master-side controller hook (docs/architecture.md, "Master
// controllers"): what the master does to the received state before the
// operator perceives it, and to the operator's force before it is sent (a
// passivity controller on the master, a force scaling, a virtual fixture).
// The scenario selects one by name (`master.controller`, default "none":
// passthrough). Pure; the master end (MasterSite) calls it offline and live.
#pragma once

#include <memory>
#include <string_view>

#include "common/core/link/link_port.hpp"
#include "common/core/model/samples.hpp"
#include "common/core/registry.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

class MasterController {
 public:
  virtual ~MasterController() = default;
  // A state accepted by the master (after its link port), before the
  // operator perceives it; may change it.
  virtual void on_state(SlaveState& state, const PortTime& time) = 0;
  // The command built from the operator's force, before the link port and
  // the channel; may change it.
  virtual void on_command(ForceCommand& command, const PortTime& time) = 0;
};

class PassthroughMasterController final : public MasterController {
 public:
  void on_state(SlaveState&, const PortTime&) override {}
  void on_command(ForceCommand&, const PortTime&) override {}
};

struct MasterControllerEntry {
  std::string_view name;
  std::string_view description;
  std::unique_ptr<MasterController> (*make)(const Scenario& scenario);
};

const Registry<MasterControllerEntry>& master_controllers();

// scenario.master.controller; std::invalid_argument naming the registered
// ones if it is not registered.
std::unique_ptr<MasterController> make_master_controller(const Scenario& scenario);

}  // namespace ffteleop
