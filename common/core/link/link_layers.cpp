#include "common/core/link/link_layers.hpp"

#include <array>

namespace ffteleop {
namespace {

std::unique_ptr<MasterPort> make_none_master(const Scenario&) {
  return std::make_unique<PassthroughMasterPort>();
}
std::unique_ptr<SlavePort> make_none_slave(const Scenario&) {
  return std::make_unique<PassthroughSlavePort>();
}

constexpr std::array<LinkLayerEntry, 1> kLinkLayers = {{
    {"none", "no link layer: samples pass unchanged", &make_none_master, &make_none_slave},
}};

constexpr Registry<LinkLayerEntry> kRegistry("link layer", kLinkLayers);

}  // namespace

const Registry<LinkLayerEntry>& link_layers() { return kRegistry; }

std::unique_ptr<MasterPort> make_master_port(const Scenario& scenario) {
  return link_layers().at(scenario.link.layer).make_master(scenario);
}

std::unique_ptr<SlavePort> make_slave_port(const Scenario& scenario) {
  return link_layers().at(scenario.link.layer).make_slave(scenario);
}

}  // namespace ffteleop
