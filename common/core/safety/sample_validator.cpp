#include "common/core/safety/sample_validator.hpp"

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
    case RejectReason::kOtherStream:
      return "other_stream";
    case RejectReason::kBadEnum:
      return "bad_enum";
  }
  return "?";
}

int StreamTracker::find(std::uint64_t stream_id) const {
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    if (streams_[i].id == stream_id) return static_cast<int>(i);
  }
  return -1;
}

int StreamTracker::slot_for_new_stream() const {
  int oldest = 0;
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    if (streams_[i].id == 0) return static_cast<int>(i);
    if (streams_[i].last_accept_ns < streams_[oldest].last_accept_ns) {
      oldest = static_cast<int>(i);
    }
  }
  return oldest;  // never the current stream: it was heard last
}

RejectReason StreamTracker::check(std::uint64_t stream_id, std::uint64_t seq, std::int64_t now_ns) {
  constexpr std::uint64_t kNegative = std::uint64_t{1} << 63;
  if (stream_id == 0) return RejectReason::kOutOfRange;  // no identity
  if (seq >= kNegative) return RejectReason::kSeqOutOfRange;
  if (seq == 0) return RejectReason::kOldOrDuplicateSeq;  // seq starts at 1
  int index = find(stream_id);
  // One stream at a time: another is heard only once the current is silent.
  if (current_ >= 0 && index != current_ &&
      now_ns - streams_[current_].last_accept_ns <= fresh_for_ns_) {
    return RejectReason::kOtherStream;
  }
  if (index >= 0) {
    // A known stream, current or returning: its seq must grow, however long
    // it was silent and whatever the slave did meanwhile.
    const Stream& known = streams_[index];
    if (seq <= known.last_seq) return RejectReason::kOldOrDuplicateSeq;
    if (seq - known.last_seq > kMaxSeqJump) return RejectReason::kSeqOutOfRange;
  } else {
    // A new stream (a restarted writer, or one heard first mid-stream) may
    // start at any seq.
    index = slot_for_new_stream();
    streams_[index] = Stream{stream_id, 0, 0};
  }
  Stream& stream = streams_[index];
  stream.last_seq = seq;
  stream.last_accept_ns = now_ns;
  current_ = index;
  return RejectReason::kNone;
}

RejectReason CommandValidator::check(const ForceCommand& c, std::int64_t monotonic_ns,
                                     std::int64_t realtime_ns) {
  RejectReason reason = RejectReason::kNone;
  if (!std::isfinite(c.force_n) || !std::isfinite(c.force_dot_nps) ||
      !std::isfinite(c.force_ddot_nps2) || !std::isfinite(c.energy_in_j) ||
      !std::isfinite(c.wave_sqrt_w)) {
    reason = RejectReason::kNonFinite;
  } else if (c.energy_in_j < 0.0) {
    // A cumulative input energy (docs/passivity.md, "Energy on the wire").
    reason = RejectReason::kOutOfRange;
  } else if (std::abs(c.force_n) > p_.max_abs_operator_force_n ||
             std::abs(c.force_dot_nps) > p_.max_abs_operator_force_rate_nps ||
             std::abs(c.force_ddot_nps2) > p_.max_abs_operator_force_accel_nps2 ||
             (c.phase != OperatorPhase::kMove && c.phase != OperatorPhase::kPush)) {
    // Bounding the derivatives keeps every product the controller forms
    // with them finite (docs/reliability.md, "Bounded commands").
    reason = RejectReason::kOutOfRange;
  } else if (p_.max_command_age_s > 0.0) {
    // In double: the difference of two arbitrary int64 stamps cannot overflow.
    const double age_s =
        (static_cast<double>(realtime_ns) - static_cast<double>(c.stamp_ns)) * 1e-9;
    if (age_s > p_.max_command_age_s || age_s < -p_.max_clock_skew_s) {
      reason = RejectReason::kStaleStamp;
    }
  }
  if (reason == RejectReason::kNone) reason = streams_.check(c.stream_id, c.seq, monotonic_ns);
  ++counts_[static_cast<int>(reason)];
  return reason;
}

RejectReason StateValidator::check(const SlaveState& s, std::int64_t monotonic_ns) {
  RejectReason reason = RejectReason::kNone;
  if (!std::isfinite(s.position_m) || !std::isfinite(s.velocity_mps) ||
      !std::isfinite(s.acceleration_mps2) || !std::isfinite(s.measured_force_n) ||
      !std::isfinite(s.control_force_n) || !std::isfinite(s.desired_force_n) ||
      !std::isfinite(s.energy_in_j) || !std::isfinite(s.wave_sqrt_w)) {
    reason = RejectReason::kNonFinite;
  } else if (s.energy_in_j < 0.0 ||
             (s.status != SlaveStatus::kActive && s.status != SlaveStatus::kSafeHold &&
              s.status != SlaveStatus::kFault)) {
    // energy_in_j is cumulative (docs/passivity.md, "Energy on the wire").
    reason = RejectReason::kOutOfRange;
  } else {
    reason = streams_.check(s.stream_id, s.seq, monotonic_ns);
  }
  ++counts_[static_cast<int>(reason)];
  return reason;
}

}  // namespace ffteleop
