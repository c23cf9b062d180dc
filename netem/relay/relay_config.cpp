#include "netem/relay/relay_config.hpp"

#include "common/edge/config/scenario_io.hpp"
#include "idl/netem.pb.h"
#include "netem/engine/spec_error.hpp"
#include "netem/engine/trace_replay.hpp"

namespace ffteleop::netem {

DirectionImpairment parse_direction(std::string_view text, const std::string& source) {
  try {
    DirectionImpairment d{std::string(text), parse_impairment(text)};
    load_traces(d.schedule);
    return d;
  } catch (const SpecError& e) {
    throw ConfigError(source + ": " + e.what());
  } catch (const TraceError& e) {
    throw ConfigError(source + ": " + e.what());
  }
}

RelayImpairments load_relay_config(const std::string& path) {
  config::NetemConfig proto;
  read_text_format_file(path, proto);
  RelayImpairments out;
  if (proto.has_forward()) out.forward = parse_direction(proto.forward(), path + ": forward");
  if (proto.has_backward()) out.backward = parse_direction(proto.backward(), path + ": backward");
  return out;
}

}  // namespace ffteleop::netem
