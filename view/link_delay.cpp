#include "view/link_delay.hpp"

namespace ffteleop::view {

double seconds_between(std::int64_t from_ns, std::int64_t to_ns) {
  return static_cast<double>(to_ns - from_ns) * 1e-9;
}

std::optional<double> round_trip_s(const SlaveState& state, std::int64_t reception_ns) {
  if (state.command_stamp_ns == 0) return std::nullopt;
  return seconds_between(state.command_stamp_ns, reception_ns);
}

namespace {

// The fields a command's and a state's delays share.
template <typename Sample>
void fill_common(const Sample& sample, LinkDirection direction, std::int64_t reception_ns,
                 int domain, LinkDelay& out) {
  out.set_stamp_ns(sample.stamp_ns);
  out.set_direction(direction);
  out.set_seq(sample.seq);
  out.set_stream_id(sample.stream_id);
  out.set_domain(domain);
  out.set_reception_stamp_ns(reception_ns);
  out.set_one_way_delay_s(seconds_between(sample.stamp_ns, reception_ns));
}

}  // namespace

void fill_link_delay(const ForceCommand& command, std::int64_t reception_ns, int domain,
                     LinkDelay& out) {
  fill_common(command, LINK_FORWARD, reception_ns, domain, out);
  out.clear_round_trip_s();
  out.set_command_seq(0);
}

void fill_link_delay(const SlaveState& state, std::int64_t reception_ns, int domain,
                     LinkDelay& out) {
  fill_common(state, LINK_BACKWARD, reception_ns, domain, out);
  if (const auto rtt = round_trip_s(state, reception_ns)) {
    out.set_round_trip_s(*rtt);
  } else {
    out.clear_round_trip_s();
  }
  out.set_command_seq(state.command_seq);
}

}  // namespace ffteleop::view
