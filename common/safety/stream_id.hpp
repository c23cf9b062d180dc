// A writer's stream identity (docs/reliability.md, "Command streams").
#pragma once

#include <cstdint>

namespace ffteleop {

// A new incarnation id for this process's stream: 64 random bits from the
// operating system, never 0. Drawn once at start-up, off the real-time path.
std::uint64_t draw_stream_id();

}  // namespace ffteleop
