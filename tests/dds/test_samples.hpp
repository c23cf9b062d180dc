// Deterministic sample contents for the DDS tests: a function of seq that
// exercises every field (negative, subnormal, huge, signed-zero, infinite and
// NaN-with-payload values, every enum value), and a bit-exact comparison. The
// transport must not touch values: rejecting non-finite ones is the core's job.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "common/core/model/samples.hpp"

namespace ffteleop::dds::testing {

inline double pattern(std::uint64_t seq, int field) {
  switch ((seq + static_cast<std::uint64_t>(field)) % 7) {
    case 0:
      return -0.0;
    case 1:
      return std::numeric_limits<double>::denorm_min() * static_cast<double>(seq);
    case 2:
      return -1.0 / 3.0 * static_cast<double>(seq);
    case 3:
      return std::numeric_limits<double>::max() / static_cast<double>(seq + 1);
    case 4:
      return -std::numeric_limits<double>::infinity();
    case 5:
      return std::bit_cast<double>(std::uint64_t{0x7ff8'0000'dead'beef} + seq);
    default:
      return std::nextafter(1.0, 2.0) * static_cast<double>(field);
  }
}

inline ForceCommand command_for(std::uint64_t seq) {
  ForceCommand c;
  c.seq = seq;
  c.stamp_ns = -static_cast<std::int64_t>(seq) * 1'000'003;
  c.force_n = pattern(seq, 0);
  c.force_dot_nps = pattern(seq, 1);
  c.force_ddot_nps2 = pattern(seq, 2);
  c.phase = seq % 2 == 0 ? OperatorPhase::kMove : OperatorPhase::kPush;
  return c;
}

inline SlaveState state_for(std::uint64_t seq) {
  SlaveState s;
  s.seq = seq;
  s.stamp_ns = static_cast<std::int64_t>(seq) * 999'983;
  s.command_seq = std::numeric_limits<std::uint64_t>::max() - seq;
  s.command_stamp_ns = std::numeric_limits<std::int64_t>::min() + static_cast<std::int64_t>(seq);
  s.position_m = pattern(seq, 0);
  s.velocity_mps = pattern(seq, 1);
  s.acceleration_mps2 = pattern(seq, 2);
  s.measured_force_n = pattern(seq, 3);
  s.control_force_n = pattern(seq, 4);
  s.desired_force_n = pattern(seq, 5);
  s.status = static_cast<SlaveStatus>(seq % 3);
  return s;
}

inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

inline bool bit_equal(const ForceCommand& a, const ForceCommand& b) {
  return a.seq == b.seq && a.stamp_ns == b.stamp_ns && same_bits(a.force_n, b.force_n) &&
         same_bits(a.force_dot_nps, b.force_dot_nps) &&
         same_bits(a.force_ddot_nps2, b.force_ddot_nps2) && a.phase == b.phase;
}

inline bool bit_equal(const SlaveState& a, const SlaveState& b) {
  return a.seq == b.seq && a.stamp_ns == b.stamp_ns && a.command_seq == b.command_seq &&
         a.command_stamp_ns == b.command_stamp_ns && same_bits(a.position_m, b.position_m) &&
         same_bits(a.velocity_mps, b.velocity_mps) &&
         same_bits(a.acceleration_mps2, b.acceleration_mps2) &&
         same_bits(a.measured_force_n, b.measured_force_n) &&
         same_bits(a.control_force_n, b.control_force_n) &&
         same_bits(a.desired_force_n, b.desired_force_n) && a.status == b.status;
}

}  // namespace ffteleop::dds::testing
