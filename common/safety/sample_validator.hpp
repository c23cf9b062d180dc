// Acceptance checks for received samples (INTERFACES.md: "a reader acts on the
// newest sample by seq; older, duplicate and non-finite samples are dropped and
// counted"). Pure: the caller passes the receive time.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "common/model/samples.hpp"
#include "common/scenario/scenario.hpp"

namespace ffteleop {

enum class RejectReason : std::uint8_t {
  kNone = 0,
  kNonFinite,
  kOutOfRange,
  kOldOrDuplicateSeq,
  kStaleStamp,
  kSeqOutOfRange,
};
inline constexpr int kRejectReasonCount = 6;

// A seq with the top bit set is a negative number sent unsigned; a jump this
// far ahead would make every genuine command after it look old. Either would
// lock the slave out of its master until the stream timed out.
inline constexpr std::uint64_t kMaxSeqJump = 1'000'000;

std::string_view reject_reason_name(RejectReason reason);

class CommandValidator {
 public:
  explicit CommandValidator(const SafetyParams& params) : p_(params) {}

  // Checks one command received at now_ns; an accepted one becomes the newest.
  RejectReason check(const ForceCommand& command, std::int64_t now_ns);
  std::uint64_t rejected(RejectReason reason) const { return counts_[static_cast<int>(reason)]; }
  std::uint64_t last_accepted_seq() const { return last_seq_; }
  // A restarted master begins again at seq 1: after this the next valid seq
  // is accepted whatever it is (the slave calls it while held, see
  // SupervisorOutput::forget_sequence).
  void restart_sequence() { have_seq_ = false; }

 private:
  SafetyParams p_;
  std::uint64_t last_seq_ = 0;
  bool have_seq_ = false;
  std::array<std::uint64_t, kRejectReasonCount> counts_{};
};

class StateValidator {
 public:
  RejectReason check(const SlaveState& state);
  std::uint64_t rejected(RejectReason reason) const { return counts_[static_cast<int>(reason)]; }
  // After the slave was lost, a restarted one begins again at seq 1.
  void restart_sequence() { have_seq_ = false; }

 private:
  std::uint64_t last_seq_ = 0;
  bool have_seq_ = false;
  std::array<std::uint64_t, kRejectReasonCount> counts_{};
};

}  // namespace ffteleop
