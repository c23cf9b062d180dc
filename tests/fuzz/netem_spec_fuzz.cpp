// libFuzzer target: the netem grammar (netem/engine). Any text either parses
// into a schedule or throws SpecError; nothing else may happen (no crash, no
// other exception, no sanitizer report, no hang).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "netem/engine/schedule.hpp"
#include "netem/engine/spec_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const ffteleop::netem::Schedule schedule = ffteleop::netem::parse_schedule(text);
    (void)schedule;
  } catch (const ffteleop::netem::SpecError&) {
  }
  return 0;
}
