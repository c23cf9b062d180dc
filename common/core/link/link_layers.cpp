#include "common/core/link/link_layers.hpp"

#include <array>

#include "common/core/link/tdpa.hpp"
#include "common/core/link/wave.hpp"

namespace ffteleop {
namespace {

std::unique_ptr<MasterPort> make_none_master(const Scenario&) {
  return std::make_unique<PassthroughMasterPort>();
}
std::unique_ptr<SlavePort> make_none_slave(const Scenario&) {
  return std::make_unique<PassthroughSlavePort>();
}

std::unique_ptr<MasterPort> make_tdpa_master(const Scenario& s) {
  return std::make_unique<TdpaMasterPort>(s.passivity.tdpa);
}
std::unique_ptr<SlavePort> make_tdpa_slave(const Scenario& s) {
  return std::make_unique<TdpaSlavePort>(s.passivity.tdpa);
}
std::unique_ptr<MasterPort> make_wave_master(const Scenario& s) {
  return std::make_unique<WaveMasterPort>(s.passivity.wave);
}
std::unique_ptr<SlavePort> make_wave_slave(const Scenario& s) {
  return std::make_unique<WaveSlavePort>(s.passivity.wave);
}

constexpr std::array<LinkLayerEntry, 3> kLinkLayers = {{
    {"none", "no passivity layer: samples pass unchanged (the paper)", &make_none_master,
     &make_none_slave},
    {"tdpa", "time-domain passivity: observer and controller at each port", &make_tdpa_master,
     &make_tdpa_slave},
    {"wave", "wave variables with impedance passivity.wave.impedance_n_s_per_m", &make_wave_master,
     &make_wave_slave},
}};

constexpr Registry<LinkLayerEntry> kRegistry("passivity method", kLinkLayers);

}  // namespace

const Registry<LinkLayerEntry>& link_layers() { return kRegistry; }

std::unique_ptr<MasterPort> make_master_port(const Scenario& scenario) {
  return link_layers().at(scenario.passivity.method).make_master(scenario);
}

std::unique_ptr<SlavePort> make_slave_port(const Scenario& scenario) {
  return link_layers().at(scenario.passivity.method).make_slave(scenario);
}

}  // namespace ffteleop
