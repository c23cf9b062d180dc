// A writer's stream identity (docs/reliability.md, "Command streams"): drawn
// from the operating system, so it lives at the edge, not in the pure core.
#pragma once

#include <cstdint>

namespace ffteleop {

// A new incarnation id for this process's stream: 64 random bits from the
// operating system, never 0. Drawn once at start-up, off the real-time path.
std::uint64_t draw_stream_id();

}  // namespace ffteleop
