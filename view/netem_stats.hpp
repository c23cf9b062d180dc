// The /netem/stats channel's message (idl/view.proto NetemStats) from one
// ffteleop/netem_stats sample, field for field (docs/view.md "Channels").
#pragma once

#include "common/edge/dds/netem_stats_sample.hpp"
#include "idl/view.pb.h"

namespace ffteleop::view {

// `direction_valid` false (an enum value the IDL does not define):
// direction LINK_DIRECTION_UNSPECIFIED.
void to_proto(const dds::NetemStatsSample& in, bool direction_valid, NetemStats& out);

}  // namespace ffteleop::view
