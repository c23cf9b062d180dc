// The scenario options every lab command shares: --preset, --config,
// --passivity, --set, --print-config. One place, so every command reads a scenario the same way.
#pragma once

#include <boost/program_options.hpp>
#include <string>
#include <vector>

#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

struct ScenarioOptions {
  std::string preset = "paper";
  std::string config_path;
  std::vector<std::string> overrides;
  std::string passivity;  // --passivity: passivity.method, before the --set overrides
  bool print_config = false;

  void add_to(boost::program_options::options_description& options);
  // Preset, then the file merged over it, then --passivity, then each --set in
  // order. Throws ConfigError.
  Scenario resolve() const;
};

// "field: old -> new" for every field where `scenario` differs from `reference`.
std::vector<std::string> scenario_differences(const Scenario& reference, const Scenario& scenario);

}  // namespace ffteleop
