// libFuzzer target: the recording reader (common/edge/record). Any bytes either
// are refused at open (std::runtime_error naming the file) or read record by
// record until a clean end or a stop reason; no partial record is returned.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "common/edge/record/recording_reader.hpp"
#include "tests/fuzz/fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ffteleop::fuzz::write_scratch(data, size, ".rec");
  try {
    ffteleop::RecordingReader reader(path);
    std::uint64_t records = 0;
    while (reader.next()) ++records;
    // Every complete record counted, and the stop offset inside the file.
    if (reader.records_read() < records || reader.stop_offset() > size) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
