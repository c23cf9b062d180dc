// The registry of link layers (common/core/registry.hpp): each entry makes the
// master's and the slave's port of one layer (link_port.hpp). The scenario
// selects one by name (`passivity.method`, default "none"; docs/passivity.md).
// A new layer is its own files plus one row of the table in link_layers.cpp.
#pragma once

#include <memory>
#include <string_view>

#include "common/core/link/link_port.hpp"
#include "common/core/registry.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

struct LinkLayerEntry {
  std::string_view name;
  std::string_view description;
  std::unique_ptr<MasterPort> (*make_master)(const Scenario& scenario);
  std::unique_ptr<SlavePort> (*make_slave)(const Scenario& scenario);
};

const Registry<LinkLayerEntry>& link_layers();

// The ports of scenario.passivity.method; std::invalid_argument naming the
// registered ones if it is not registered.
std::unique_ptr<MasterPort> make_master_port(const Scenario& scenario);
std::unique_ptr<SlavePort> make_slave_port(const Scenario& scenario);

}  // namespace ffteleop
