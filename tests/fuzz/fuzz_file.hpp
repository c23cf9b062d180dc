// For fuzz targets whose code under test reads a file: the input written to
// one scratch file per process (tmpfs-backed /dev/shm when there is one).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ffteleop::fuzz {

// Removed when the fuzzer exits normally (libFuzzer calls exit() at the end of
// -max_total_time); after a crash it stays for inspection.
struct ScratchFile {
  std::string path;
  ~ScratchFile() { std::remove(path.c_str()); }
};

inline const std::string& scratch_path(const char* suffix) {
  static const ScratchFile file{[suffix] {
    const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    return std::string(dir) + "/ffteleop-fuzz-" + std::to_string(getpid()) + suffix;
  }()};
  return file.path;
}

inline const std::string& write_scratch(const std::uint8_t* data, std::size_t size,
                                        const char* suffix) {
  const std::string& path = scratch_path(suffix);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) __builtin_trap();  // the harness itself is broken
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

}  // namespace ffteleop::fuzz
