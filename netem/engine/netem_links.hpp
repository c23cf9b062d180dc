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
// The trailing stream_id is 8-aligned after the 4-byte enum: 4 bytes of padding.
inline constexpr std::size_t kForceCommandWireBytes = 4 + 5 * 8 + 4 + 4 + 8;  // 60
inline constexpr std::size_t kSlaveStateWireBytes = 4 + 10 * 8 + 4 + 4 + 8;   // 100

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
