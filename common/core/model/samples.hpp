// The two samples the master and the slave exchange (docs/interfaces.md topics
// `ffteleop/command` and `ffteleop/state`), as plain structs for the core.
#pragma once

#include <cstdint>

namespace ffteleop {

enum class OperatorPhase : std::uint8_t { kMove = 0, kPush = 1 };
enum class SlaveStatus : std::uint8_t { kActive = 0, kSafeHold = 1, kFault = 2 };

// "ACTIVE", "SAFE_HOLD", "FAULT": the IDL's names, for logs and status lines.
constexpr const char* slave_status_name(SlaveStatus status) {
  switch (status) {
    case SlaveStatus::kActive:
      return "ACTIVE";
    case SlaveStatus::kSafeHold:
      return "SAFE_HOLD";
    case SlaveStatus::kFault:
      return "FAULT";
  }
  return "?";
}

struct ForceCommand {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  double force_n = 0.0;          // operator force Fh
  double force_dot_nps = 0.0;    // Ḟh, exact from the operator filter's state
  double force_ddot_nps2 = 0.0;  // F̈h
  OperatorPhase phase = OperatorPhase::kMove;
  // Incarnation of the writing master, drawn at its start-up (never 0): seq
  // is monotonic per stream, and a restarted master is a new stream
  // (docs/reliability.md, "Command streams").
  std::uint64_t stream_id = 0;
  // The passivity layer's fields (docs/passivity.md, "On the wire"); 0 with none.
  // TDPA: the energy the master's port has put into the channel since it started
  // (cumulative, never decreasing). Wave variables: the energy of the waves
  // it has sent, ½∫u² dt.
  double energy_in_j = 0.0;
  double wave_sqrt_w = 0.0;  // wave variables: the forward wave u [√W]
};

struct SlaveState {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::uint64_t command_seq = 0;  // echo of the last applied command
  std::int64_t command_stamp_ns = 0;
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double acceleration_mps2 = 0.0;
  double measured_force_n = 0.0;
  double control_force_n = 0.0;
  double desired_force_n = 0.0;
  SlaveStatus status = SlaveStatus::kActive;
  std::uint64_t stream_id = 0;  // incarnation of the writing slave, as ForceCommand's
  // As ForceCommand's, for the slave's port (wave variables: the returning wave v).
  double energy_in_j = 0.0;
  double wave_sqrt_w = 0.0;
};

}  // namespace ffteleop
