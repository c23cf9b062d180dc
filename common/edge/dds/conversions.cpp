#include "common/edge/dds/conversions.hpp"

namespace ffteleop::dds {

namespace {

// Spelled out case by case (not a cast) so that a renumbered enumerator on
// either side is a compile-visible change here rather than a silent remap.
ffteleop::msg::OperatorPhase to_wire(OperatorPhase phase) {
  switch (phase) {
    case OperatorPhase::kMove:
      return ffteleop::msg::MOVE;
    case OperatorPhase::kPush:
      return ffteleop::msg::PUSH;
  }
  return ffteleop::msg::MOVE;  // unreachable for valid enumerators
}

ffteleop::msg::SlaveStatus to_wire(SlaveStatus status) {
  switch (status) {
    case SlaveStatus::kActive:
      return ffteleop::msg::ACTIVE;
    case SlaveStatus::kSafeHold:
      return ffteleop::msg::SAFE_HOLD;
    case SlaveStatus::kFault:
      return ffteleop::msg::FAULT;
  }
  return ffteleop::msg::FAULT;  // unreachable for valid enumerators
}

bool from_wire(ffteleop::msg::OperatorPhase in, OperatorPhase& out) {
  switch (in) {
    case ffteleop::msg::MOVE:
      out = OperatorPhase::kMove;
      return true;
    case ffteleop::msg::PUSH:
      out = OperatorPhase::kPush;
      return true;
  }
  return false;
}

bool from_wire(ffteleop::msg::SlaveStatus in, SlaveStatus& out) {
  switch (in) {
    case ffteleop::msg::ACTIVE:
      out = SlaveStatus::kActive;
      return true;
    case ffteleop::msg::SAFE_HOLD:
      out = SlaveStatus::kSafeHold;
      return true;
    case ffteleop::msg::FAULT:
      out = SlaveStatus::kFault;
      return true;
  }
  return false;
}

ffteleop::msg::NetemDirection to_wire(NetemDirection direction) {
  switch (direction) {
    case NetemDirection::kForward:
      return ffteleop::msg::FORWARD;
    case NetemDirection::kBackward:
      return ffteleop::msg::BACKWARD;
  }
  return ffteleop::msg::FORWARD;  // unreachable for valid enumerators
}

bool from_wire(ffteleop::msg::NetemDirection in, NetemDirection& out) {
  switch (in) {
    case ffteleop::msg::FORWARD:
      out = NetemDirection::kForward;
      return true;
    case ffteleop::msg::BACKWARD:
      out = NetemDirection::kBackward;
      return true;
  }
  return false;
}

}  // namespace

void to_wire(const ForceCommand& in, ffteleop::msg::ForceCommand& out) {
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.force_n(in.force_n);
  out.force_dot_nps(in.force_dot_nps);
  out.force_ddot_nps2(in.force_ddot_nps2);
  out.phase(to_wire(in.phase));
  out.stream_id(in.stream_id);
  out.energy_in_j(in.energy_in_j);
  out.wave_sqrt_w(in.wave_sqrt_w);
}

void to_wire(const SlaveState& in, ffteleop::msg::SlaveState& out) {
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.command_seq(in.command_seq);
  out.command_stamp_ns(in.command_stamp_ns);
  out.position_m(in.position_m);
  out.velocity_mps(in.velocity_mps);
  out.acceleration_mps2(in.acceleration_mps2);
  out.measured_force_n(in.measured_force_n);
  out.control_force_n(in.control_force_n);
  out.desired_force_n(in.desired_force_n);
  out.status(to_wire(in.status));
  out.stream_id(in.stream_id);
  out.energy_in_j(in.energy_in_j);
  out.wave_sqrt_w(in.wave_sqrt_w);
}

bool from_wire(const ffteleop::msg::ForceCommand& in, ForceCommand& out) {
  out.seq = in.seq();
  out.stamp_ns = in.stamp_ns();
  out.force_n = in.force_n();
  out.force_dot_nps = in.force_dot_nps();
  out.force_ddot_nps2 = in.force_ddot_nps2();
  out.stream_id = in.stream_id();
  out.energy_in_j = in.energy_in_j();
  out.wave_sqrt_w = in.wave_sqrt_w();
  return from_wire(in.phase(), out.phase);
}

bool from_wire(const ffteleop::msg::SlaveState& in, SlaveState& out) {
  out.seq = in.seq();
  out.stamp_ns = in.stamp_ns();
  out.command_seq = in.command_seq();
  out.command_stamp_ns = in.command_stamp_ns();
  out.position_m = in.position_m();
  out.velocity_mps = in.velocity_mps();
  out.acceleration_mps2 = in.acceleration_mps2();
  out.measured_force_n = in.measured_force_n();
  out.control_force_n = in.control_force_n();
  out.desired_force_n = in.desired_force_n();
  out.stream_id = in.stream_id();
  out.energy_in_j = in.energy_in_j();
  out.wave_sqrt_w = in.wave_sqrt_w();
  return from_wire(in.status(), out.status);
}

void to_wire(const OperatorForceSample& in, ffteleop::msg::OperatorForce& out) {
  out.device_id(in.device_id);
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.force_n(in.force_n);
  out.force_dot_nps(in.force_dot_nps);
  out.force_ddot_nps2(in.force_ddot_nps2);
  out.has_derivatives(in.has_derivatives);
}

bool from_wire(const ffteleop::msg::OperatorForce& in, OperatorForceSample& out) {
  out.device_id = in.device_id();
  out.seq = in.seq();
  out.stamp_ns = in.stamp_ns();
  out.force_n = in.force_n();
  out.force_dot_nps = in.force_dot_nps();
  out.force_ddot_nps2 = in.force_ddot_nps2();
  out.has_derivatives = in.has_derivatives();
  return true;
}

void to_wire(const NetemStatsSample& in, ffteleop::msg::NetemStats& out) {
  out.stream_id(in.stream_id);
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.elapsed_ns(in.elapsed_ns);
  out.direction(to_wire(in.direction));
  out.samples_in(in.samples_in);
  out.forwarded(in.forwarded);
  out.dropped(in.dropped);
  out.over_limit(in.over_limit);
  out.duplicated(in.duplicated);
  out.reordered(in.reordered);
  out.write_failures(in.write_failures);
  out.in_flight(in.in_flight);
  out.max_in_flight(in.max_in_flight);
  out.delay_count(in.delay_count);
  out.added_delay_p50_ms(in.added_delay_p50_ms);
  out.added_delay_p99_ms(in.added_delay_p99_ms);
  out.added_delay_max_ms(in.added_delay_max_ms);
  out.release_late_p99_us(in.release_late_p99_us);
  // From the NUL-terminated array: Fast DDS 2.9's fixed_string::assign()
  // does not terminate what it copies, operator= does.
  out.spec() = in.spec.data();
}

bool from_wire(const ffteleop::msg::NetemStats& in, NetemStatsSample& out) {
  out.stream_id = in.stream_id();
  out.seq = in.seq();
  out.stamp_ns = in.stamp_ns();
  out.elapsed_ns = in.elapsed_ns();
  out.samples_in = in.samples_in();
  out.forwarded = in.forwarded();
  out.dropped = in.dropped();
  out.over_limit = in.over_limit();
  out.duplicated = in.duplicated();
  out.reordered = in.reordered();
  out.write_failures = in.write_failures();
  out.in_flight = in.in_flight();
  out.max_in_flight = in.max_in_flight();
  out.delay_count = in.delay_count();
  out.added_delay_p50_ms = in.added_delay_p50_ms();
  out.added_delay_p99_ms = in.added_delay_p99_ms();
  out.added_delay_max_ms = in.added_delay_max_ms();
  out.release_late_p99_us = in.release_late_p99_us();
  // Never cut: both hold 256 bytes.
  (void)out.set_spec(std::string_view(in.spec().c_str(), in.spec().size()));
  return from_wire(in.direction(), out.direction);
}

}  // namespace ffteleop::dds
