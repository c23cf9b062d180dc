#include "common/safety/sample_validator.hpp"

#include <cmath>

namespace ffteleop {

std::string_view reject_reason_name(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNone:
      return "none";
    case RejectReason::kNonFinite:
      return "non_finite";
    case RejectReason::kOutOfRange:
      return "out_of_range";
    case RejectReason::kOldOrDuplicateSeq:
      return "old_or_duplicate_seq";
    case RejectReason::kStaleStamp:
      return "stale_stamp";
    case RejectReason::kSeqOutOfRange:
      return "seq_out_of_range";
  }
  return "?";
}

namespace {

// Sequence numbers start at 1 and only grow: 0 or a repeat is never valid.
bool is_newer(std::uint64_t seq, bool have_seq, std::uint64_t last_seq) {
  return seq > 0 && (!have_seq || seq > last_seq);
}

bool is_plausible_seq(std::uint64_t seq, bool have_seq, std::uint64_t last_seq) {
  constexpr std::uint64_t kNegative = std::uint64_t{1} << 63;
  return seq < kNegative && (!have_seq || seq <= last_seq || seq - last_seq <= kMaxSeqJump);
}

}  // namespace

RejectReason CommandValidator::check(const ForceCommand& c, std::int64_t now_ns) {
  RejectReason reason = RejectReason::kNone;
  if (!std::isfinite(c.force_n) || !std::isfinite(c.force_dot_nps) ||
      !std::isfinite(c.force_ddot_nps2)) {
    reason = RejectReason::kNonFinite;
  } else if (std::abs(c.force_n) > p_.max_abs_operator_force_n ||
             (c.phase != OperatorPhase::kMove && c.phase != OperatorPhase::kPush)) {
    reason = RejectReason::kOutOfRange;
  } else if (!is_plausible_seq(c.seq, have_seq_, last_seq_)) {
    reason = RejectReason::kSeqOutOfRange;
  } else if (!is_newer(c.seq, have_seq_, last_seq_)) {
    reason = RejectReason::kOldOrDuplicateSeq;
  } else if (p_.max_command_age_s > 0.0 &&
             static_cast<double>(now_ns - c.stamp_ns) * 1e-9 > p_.max_command_age_s) {
    reason = RejectReason::kStaleStamp;
  }
  ++counts_[static_cast<int>(reason)];
  if (reason == RejectReason::kNone) {
    last_seq_ = c.seq;
    have_seq_ = true;
  }
  return reason;
}

RejectReason StateValidator::check(const SlaveState& s) {
  RejectReason reason = RejectReason::kNone;
  if (!std::isfinite(s.position_m) || !std::isfinite(s.velocity_mps) ||
      !std::isfinite(s.acceleration_mps2) || !std::isfinite(s.measured_force_n) ||
      !std::isfinite(s.control_force_n) || !std::isfinite(s.desired_force_n)) {
    reason = RejectReason::kNonFinite;
  } else if (!is_plausible_seq(s.seq, have_seq_, last_seq_)) {
    reason = RejectReason::kSeqOutOfRange;
  } else if (!is_newer(s.seq, have_seq_, last_seq_)) {
    reason = RejectReason::kOldOrDuplicateSeq;
  }
  ++counts_[static_cast<int>(reason)];
  if (reason == RejectReason::kNone) {
    last_seq_ = s.seq;
    have_seq_ = true;
  }
  return reason;
}

}  // namespace ffteleop
