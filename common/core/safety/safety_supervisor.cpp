#include "common/core/safety/safety_supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

SupervisorOutput SafetySupervisor::update(const SupervisorInput& in) {
  const double dt_s =
      have_update_
          ? std::clamp(static_cast<double>(in.now_ns - last_update_ns_) * 1e-9, 0.0, kMaxRampStepS)
          : 0.0;
  last_update_ns_ = in.now_ns;
  have_update_ = true;

  // Count deadline misses that were not followed by a fresh command.
  const std::uint64_t new_misses = in.deadline_missed_total - deadline_seen_;
  deadline_seen_ = in.deadline_missed_total;
  // The resume run is unbroken only if no gap within it exceeds resume_max_gap_s.
  if (!have_accepted_ ||
      static_cast<double>(in.now_ns - last_accept_ns_) * 1e-9 > p_.resume_max_gap_s) {
    fresh_in_a_row_ = 0;
  }
  if (in.command_accepted) {
    if (status_ != SlaveStatus::kActive) {
      fresh_in_a_row_ = std::min(fresh_in_a_row_ + 1, p_.fresh_commands_to_resume);
    }
    deadline_misses_in_a_row_ = 0;
    last_accept_ns_ = in.now_ns;
    have_accepted_ = true;
  } else {
    deadline_misses_in_a_row_ = std::min(
        deadline_misses_in_a_row_ + static_cast<int>(std::min<std::uint64_t>(new_misses, 1000)),
        p_.deadline_misses_to_hold);
  }

  const SlaveStatus before = status_;
  const bool timed_out =
      !have_accepted_ ||
      static_cast<double>(in.now_ns - last_accept_ns_) * 1e-9 > p_.command_timeout_s;
  if (status_ == SlaveStatus::kActive) {
    HoldCause cause = HoldCause::kNone;
    if (!in.writer_alive) {
      cause = HoldCause::kLiveliness;
    } else if (timed_out) {
      cause = HoldCause::kTimeout;
    } else if (deadline_misses_in_a_row_ >= p_.deadline_misses_to_hold) {
      cause = HoldCause::kDeadline;
    }
    if (cause != HoldCause::kNone) {
      status_ = SlaveStatus::kSafeHold;
      cause_ = cause;
      fresh_in_a_row_ = 0;
    }
  } else if (status_ == SlaveStatus::kSafeHold) {
    if (in.writer_alive && fresh_in_a_row_ >= p_.fresh_commands_to_resume) {
      status_ = SlaveStatus::kActive;
      cause_ = HoldCause::kNone;
      deadline_misses_in_a_row_ = 0;
      fresh_in_a_row_ = 0;
      // A ramp of a command that is already near zero would change nothing
      // but the start of every run (docs/reliability.md, "Safe hold").
      if (std::abs(in.command_force_n) * (1.0 - hold_factor_) <= p_.max_activation_step_n) {
        hold_factor_ = 1.0;
      }
    }
  }

  // Ramp the hold factor towards its target at the configured rates.
  if (status_ == SlaveStatus::kActive) {
    hold_factor_ = std::min(1.0, hold_factor_ + dt_s / p_.resume_ramp_s);
  } else {
    hold_factor_ = std::max(0.0, hold_factor_ - dt_s / p_.hold_ramp_s);
  }

  SupervisorOutput out;
  out.status = status_;
  out.hold_factor = hold_factor_;
  out.status_changed = status_ != before;
  out.cause = cause_;
  return out;
}

ForceCommand SafetySupervisor::apply(const ForceCommand& command, double hold_factor) {
  ForceCommand scaled = command;
  scaled.force_n *= hold_factor;
  scaled.force_dot_nps *= hold_factor;
  scaled.force_ddot_nps2 *= hold_factor;
  return scaled;
}

}  // namespace ffteleop
