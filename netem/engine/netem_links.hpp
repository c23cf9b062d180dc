// The offline simulator's links through the impairment engine: what
// `ffteleop sim --netem-forward/--netem-backward` and the offline side of
// `ffteleop run` use, so that they see the same impairment as the live relay.
#pragma once

#include <cstddef>
#include <memory>

#include "common/core/model/samples.hpp"
#include "common/core/sim/simulator.hpp"
#include "netem/engine/netem_channel.hpp"
#include "netem/engine/schedule.hpp"

namespace ffteleop::netem {

// Serialized sizes on the wire (XCDR1 with its 4-byte encapsulation header),
// what `rate` and `slot bytes` count per sample, live and offline alike.
// XCDR1 aligns each primitive to its size, counted from the end of the
// header. ForceCommand: seq, stamp_ns and three doubles (40 bytes), the 4-byte
// enum at 40, 4 bytes of padding so that stream_id is 8-aligned at 48, then
// energy_in_j and wave_sqrt_w at 56 and 64 (already aligned): 72 + 4.
// SlaveState: ten 8-byte fields (80), the enum at 80, 4 of padding, stream_id
// at 88, the two doubles at 96 and 104: 112 + 4.
inline constexpr std::size_t kForceCommandWireBytes = 4 + 5 * 8 + 4 + 4 + 8 + 2 * 8;  // 76
inline constexpr std::size_t kSlaveStateWireBytes = 4 + 10 * 8 + 4 + 4 + 8 + 2 * 8;   // 116

// Traces in the schedules must be loaded (load_traces()).
inline SimulationLinks netem_links(const Schedule& forward, const Schedule& backward) {
  SimulationLinks links;
  links.forward = std::make_unique<NetemChannel<ForceCommand>>(ImpairmentEngine(forward),
                                                               kForceCommandWireBytes);
  links.backward =
      std::make_unique<NetemChannel<SlaveState>>(ImpairmentEngine(backward), kSlaveStateWireBytes);
  return links;
}

}  // namespace ffteleop::netem
