// ffteleop-netem's impairments from the command line and its --config file
// (idl/netem.proto, protobuf text format). Edge code: reads files (the
// config and any trace it names).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "netem/engine/schedule.hpp"

namespace ffteleop::netem {

// The impairment of one direction as given and as parsed, traces loaded.
struct DirectionImpairment {
  std::string text;  // as written
  Schedule schedule;
};

struct RelayImpairments {
  std::optional<DirectionImpairment> forward;   // master → slave (commands)
  std::optional<DirectionImpairment> backward;  // slave → master (states)
};

// A spec or a schedule (parse_impairment()), its traces loaded. Throws
// ConfigError "<source>: <SpecError or TraceError message>", e.g.
//   --forward: netem spec: word 2 'abc' (column 7): expected a time
DirectionImpairment parse_direction(std::string_view text, const std::string& source);

// The fields the file sets (others stay nullopt). Throws ConfigError naming
// the file (and line:column for text-format errors, the field otherwise).
RelayImpairments load_relay_config(const std::string& path);

}  // namespace ffteleop::netem
