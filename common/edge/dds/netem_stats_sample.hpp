// ffteleop/netem_stats as a plain struct (idl/ffteleop.idl, NetemStats): one
// direction's statistics of ffteleop-netem, published once per second on the
// master-side domain. Edge only (netem's relay and the viewers), never the
// pure core. Fixed size: the spec text is held in place, so that reading a
// sample allocates nothing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace ffteleop::dds {

enum class NetemDirection : std::uint8_t {
  kForward,   // master -> slave: ffteleop/command
  kBackward,  // slave -> master: ffteleop/state
};

struct NetemStatsSample {
  static constexpr std::size_t kSpecMax = 256;  // IDL string<256>

  std::uint64_t stream_id = 0;  // netem's incarnation, never 0
  std::uint64_t seq = 0;        // the publication's number, from 1; both directions share it
  std::int64_t stamp_ns = 0;    // netem's CLOCK_REALTIME at publication
  std::int64_t elapsed_ns = 0;  // since netem began forwarding
  NetemDirection direction = NetemDirection::kForward;
  std::uint64_t samples_in = 0;
  std::uint64_t forwarded = 0;
  std::uint64_t dropped = 0;     // by the loss model
  std::uint64_t over_limit = 0;  // copies refused by a full queue, not in dropped
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t in_flight = 0;
  std::uint64_t max_in_flight = 0;
  std::uint64_t delay_count = 0;  // copies the delay figures below cover
  // Over the run so far; NaN while delay_count is 0.
  double added_delay_p50_ms = 0.0;
  double added_delay_p99_ms = 0.0;
  double added_delay_max_ms = 0.0;
  double release_late_p99_us = 0.0;
  // The spec as given, NUL-terminated, cut at kSpecMax bytes.
  std::array<char, kSpecMax + 1> spec{};

  std::string_view spec_text() const { return {spec.data(), std::strlen(spec.data())}; }
  // Copies `text`, cut at kSpecMax bytes; returns false if it was cut.
  bool set_spec(std::string_view text) {
    const std::size_t n = text.size() < kSpecMax ? text.size() : kSpecMax;
    std::memcpy(spec.data(), text.data(), n);
    spec[n] = '\0';
    return n == text.size();
  }
};

}  // namespace ffteleop::dds
