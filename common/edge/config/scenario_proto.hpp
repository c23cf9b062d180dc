// Conversion between the typed Scenario and its protobuf message
// (idl/scenario.proto). Conversion does not validate; see scenario_io.hpp.
#pragma once

#include <string_view>
#include <vector>

#include "common/core/scenario/scenario.hpp"
#include "idl/scenario.pb.h"

namespace ffteleop {

// Every field of `s`, each marked present.
config::Scenario to_proto(const Scenario& s);

// `base` with each field that is present in `proto` replaced by its value. An
// enum number unknown to CommandFilterMode (proto3 enums are open) is kept, for
// validate() to report.
Scenario from_proto(const config::Scenario& proto, const Scenario& base);

// The fields a dotted path (e.g. "backstepping.rbf_eps.position_m.count")
// walks through in config::Scenario, outermost first; empty if it names none.
std::vector<const google::protobuf::FieldDescriptor*> find_field_path(std::string_view path);

}  // namespace ffteleop
