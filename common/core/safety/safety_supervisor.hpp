// The slave's safe hold (docs/reliability.md, "Safe hold"): ACTIVE →
// SAFE_HOLD → ACTIVE.
//
// SAFE_HOLD is entered when no command has been accepted for the timeout (our
// own watchdog, which also covers "never received"), when DDS reports missed
// deadlines in a row, or when the command writer loses liveliness. In SAFE_HOLD
// the last command is scaled by a hold factor that ramps linearly to zero while
// the controller keeps running, so the tool is slowed and backed off, never
// jerked. After an unbroken run of fresh commands it is ACTIVE again and the
// factor ramps back to one, on every activation (the first one and a
// restarted slave's too) unless the whole step it would ramp is at most
// safety.max_activation_step_n. Pure: it steps on (inputs, now), now on the
// monotonic clock, so a step of the wall clock neither holds nor keeps it active.
#pragma once

#include <cstdint>

#include "common/core/model/samples.hpp"
#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// What the loop observed during one period.
struct SupervisorInput {
  std::int64_t now_ns = 0;                  // CLOCK_MONOTONIC
  bool command_accepted = false;            // at least one fresh command this period
  std::uint64_t deadline_missed_total = 0;  // DDS counter (monotonic)
  bool writer_alive = true;                 // DDS liveliness of the command writer
  double command_force_n = 0.0;             // the last accepted command's Fh
};

enum class HoldCause : std::uint8_t { kNone, kNeverReceived, kTimeout, kDeadline, kLiveliness };

struct SupervisorOutput {
  SlaveStatus status = SlaveStatus::kSafeHold;
  double hold_factor = 0.0;  // scale applied to the command, in [0, 1]
  bool status_changed = false;
  HoldCause cause = HoldCause::kNeverReceived;
};

// The ramps advance by at most this much per update: a loop that stalled
// (or was stopped) for longer moves the hold factor by one such step, never
// from full to zero in one tick.
inline constexpr double kMaxRampStepS = 0.01;

class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SafetyParams& params) : p_(params) {}

  SupervisorOutput update(const SupervisorInput& in);
  // The command to apply: the last accepted one scaled by the hold factor.
  static ForceCommand apply(const ForceCommand& command, double hold_factor);

 private:
  SafetyParams p_;
  SlaveStatus status_ = SlaveStatus::kSafeHold;
  HoldCause cause_ = HoldCause::kNeverReceived;
  bool have_accepted_ = false;
  double hold_factor_ = 0.0;
  std::int64_t last_accept_ns_ = 0;
  std::int64_t last_update_ns_ = 0;
  bool have_update_ = false;
  int fresh_in_a_row_ = 0;  // counted while held only, up to fresh_commands_to_resume
  std::uint64_t deadline_seen_ = 0;
  int deadline_misses_in_a_row_ = 0;
};

}  // namespace ffteleop
