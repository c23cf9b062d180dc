#include "common/edge/rt/stream_id.hpp"

#include <random>

namespace ffteleop {

std::uint64_t draw_stream_id() {
  std::random_device device;
  std::uint64_t id = 0;
  while (id == 0) {
    id = (static_cast<std::uint64_t>(device()) << 32) ^ static_cast<std::uint64_t>(device());
  }
  return id;
}

}  // namespace ffteleop
