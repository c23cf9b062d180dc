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
};
inline constexpr int kRejectReasonCount = 5;
std::string_view reject_reason_name(RejectReason reason);

class CommandValidator {
 public:
  explicit CommandValidator(const SafetyParams& params) : p_(params) {}

  // Checks one command received at now_ns; an accepted one becomes the newest.
  RejectReason check(const ForceCommand& command, std::int64_t now_ns);
  std::uint64_t rejected(RejectReason reason) const { return counts_[static_cast<int>(reason)]; }
  std::uint64_t last_accepted_seq() const { return last_seq_; }
  // After the command stream timed out or its writer died, a restarted master
  // may begin again at seq 1: the next valid seq is accepted whatever it is.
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

 private:
  std::uint64_t last_seq_ = 0;
  bool have_seq_ = false;
  std::array<std::uint64_t, kRejectReasonCount> counts_{};
};

}  // namespace ffteleop
