// The /link channel's message (idl/view.proto LinkDelay) from one received
// sample: its one-way delay, and for a state the round trip of the command it
// answers (docs/view.md "Channels"). Pure: the reception stamp is given.
#pragma once

#include <cstdint>
#include <optional>

#include "common/core/model/samples.hpp"
#include "idl/view.pb.h"

namespace ffteleop::view {

// (to_ns - from_ns) in seconds; negative when `to` is earlier (clocks of two
// hosts out of step).
double seconds_between(std::int64_t from_ns, std::int64_t to_ns);

// A state's round trip: reception - command_stamp_ns; nullopt before the
// slave has applied a command (command_stamp_ns 0).
std::optional<double> round_trip_s(const SlaveState& state, std::int64_t reception_ns);

// Fill `out` (every field set; round_trip_s cleared for commands).
void fill_link_delay(const ForceCommand& command, std::int64_t reception_ns, int domain,
                     LinkDelay& out);
void fill_link_delay(const SlaveState& state, std::int64_t reception_ns, int domain,
                     LinkDelay& out);

}  // namespace ffteleop::view
