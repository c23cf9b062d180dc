// libFuzzer target: the configuration parsers. The same bytes are read as a
// scenario file (idl/scenario.proto), an experiment file (idl/experiment.proto,
// which also expands and validates every sweep point) and a netem config
// (idl/netem.proto). Each either loads or throws ConfigError.
#include <cstddef>
#include <cstdint>

#include "common/edge/config/scenario_io.hpp"
#include "lab/sweep/experiment.hpp"
#include "netem/relay/relay_config.hpp"
#include "tests/fuzz/fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ffteleop;
  const std::string& path = fuzz::write_scratch(data, size, ".pbtxt");
  try {
    load_scenario_file(path, preset_scenario("paper"));
  } catch (const ConfigError&) {
  }
  try {
    // A million-point sweep is valid but takes the loader seconds to expand
    // and check: the fuzzer explores the grammar with at most 300 points.
    load_experiment(path, 300);
  } catch (const ConfigError&) {
  }
  try {
    netem::load_relay_config(path);
  } catch (const ConfigError&) {
  }
  return 0;
}
