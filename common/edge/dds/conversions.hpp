// Core structs (common/core/model/samples.hpp) <-> the IDL types fastddsgen makes
// from idl/ffteleop.idl. Every field is copied bit for bit; enums map by name.
// The writing direction cannot fail. The reading direction fails only when an
// enum carries a value our IDL does not define (a foreign or newer writer):
// there is no exact core value for it.
#pragma once

#include "common/core/model/external_device_source.hpp"
#include "common/core/model/samples.hpp"
#include "common/edge/dds/netem_stats_sample.hpp"
#include "idl/dds/ffteleop.h"

namespace ffteleop::dds {

void to_wire(const ForceCommand& in, ffteleop::msg::ForceCommand& out);
void to_wire(const SlaveState& in, ffteleop::msg::SlaveState& out);
void to_wire(const OperatorForceSample& in, ffteleop::msg::OperatorForce& out);
void to_wire(const NetemStatsSample& in, ffteleop::msg::NetemStats& out);

// False (and `out` unspecified) if an enum is out of range.
[[nodiscard]] bool from_wire(const ffteleop::msg::ForceCommand& in, ForceCommand& out);
[[nodiscard]] bool from_wire(const ffteleop::msg::SlaveState& in, SlaveState& out);
// OperatorForce has no enum: always true.
[[nodiscard]] bool from_wire(const ffteleop::msg::OperatorForce& in, OperatorForceSample& out);
// False if the direction is out of range.
[[nodiscard]] bool from_wire(const ffteleop::msg::NetemStats& in, NetemStatsSample& out);

}  // namespace ffteleop::dds
