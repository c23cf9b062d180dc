// Acceptance checks for received samples (docs/reliability.md, "What the
// slave accepts"). A reader acts only on the newest sample of one stream: a
// stream is one writer's incarnation (`stream_id`, drawn at its start-up), and
// its seq must grow. Non-finite, out-of-range, old, repeated and replayed
// samples, and samples of a second stream while the current one is fresh, are
// dropped and counted. Pure: the caller passes the clocks; no allocation.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "common/core/model/samples.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

enum class RejectReason : std::uint8_t {
  kNone = 0,
  kNonFinite,
  kOutOfRange,
  kOldOrDuplicateSeq,
  kStaleStamp,
  kSeqOutOfRange,
  kOtherStream,  // another stream's sample while the current stream is fresh
  kBadEnum,      // an enum value with no meaning on the wire (never reaches check())
};
inline constexpr int kRejectReasonCount = 8;

// A seq with the top bit set is a negative number sent unsigned; a jump this
// far ahead would make every genuine sample after it look old. Either would
// lock the reader out of its writer for the rest of the stream.
inline constexpr std::uint64_t kMaxSeqJump = 1'000'000;

std::string_view reject_reason_name(RejectReason reason);

// The per-stream half of both validators: which streams were heard, the
// newest seq of each, and which one is current. A stream is remembered for
// the whole run; only when more than kCapacity streams were heard is the one
// heard least recently forgotten (docs/reliability.md).
class StreamTracker {
 public:
  static constexpr std::size_t kCapacity = 16;

  explicit StreamTracker(double fresh_for_s) : fresh_for_ns_(seconds_to_ns(fresh_for_s)) {}

  // Decides on (stream_id, seq) received at monotonic now_ns; on kNone the
  // sample becomes its stream's newest and its stream the current one.
  RejectReason check(std::uint64_t stream_id, std::uint64_t seq, std::int64_t now_ns);
  // The stream last accepted from, 0 before any.
  std::uint64_t current_stream() const { return current_ < 0 ? 0 : streams_[current_].id; }
  std::uint64_t last_accepted_seq() const { return current_ < 0 ? 0 : streams_[current_].last_seq; }

 private:
  struct Stream {
    std::uint64_t id = 0;  // 0: free slot
    std::uint64_t last_seq = 0;
    std::int64_t last_accept_ns = 0;
  };
  static std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(s * 1e9); }
  int find(std::uint64_t stream_id) const;
  int slot_for_new_stream() const;

  std::int64_t fresh_for_ns_;
  std::array<Stream, kCapacity> streams_{};
  int current_ = -1;
};

class CommandValidator {
 public:
  explicit CommandValidator(const SafetyParams& params)
      : p_(params), streams_(params.command_timeout_s) {}

  // Checks one command received at monotonic_ns (supervision: stream
  // freshness) and realtime_ns (only to compare with the sender's stamp,
  // when safety.max_command_age_s > 0). An accepted one becomes the newest.
  RejectReason check(const ForceCommand& command, std::int64_t monotonic_ns,
                     std::int64_t realtime_ns);
  // Counts a sample refused before check() (kBadEnum, by the DDS edge).
  void count(RejectReason reason) { ++counts_[static_cast<int>(reason)]; }
  std::uint64_t rejected(RejectReason reason) const { return counts_[static_cast<int>(reason)]; }
  std::uint64_t last_accepted_seq() const { return streams_.last_accepted_seq(); }
  std::uint64_t current_stream() const { return streams_.current_stream(); }

 private:
  SafetyParams p_;
  StreamTracker streams_;
  std::array<std::uint64_t, kRejectReasonCount> counts_{};
};

// The master's check of the slave's states: the same stream rules, with the
// slave lost after `fresh_for_s` without an accepted state. A FAULT state is
// accepted like any other (the slave publishes it finite).
class StateValidator {
 public:
  explicit StateValidator(double fresh_for_s) : streams_(fresh_for_s) {}

  RejectReason check(const SlaveState& state, std::int64_t monotonic_ns);
  void count(RejectReason reason) { ++counts_[static_cast<int>(reason)]; }
  std::uint64_t rejected(RejectReason reason) const { return counts_[static_cast<int>(reason)]; }
  std::uint64_t current_stream() const { return streams_.current_stream(); }

 private:
  StreamTracker streams_;
  std::array<std::uint64_t, kRejectReasonCount> counts_{};
};

}  // namespace ffteleop
