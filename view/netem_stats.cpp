#include "view/netem_stats.hpp"

#include "common/edge/record/record_codec.hpp"

namespace ffteleop::view {

void to_proto(const dds::NetemStatsSample& in, bool direction_valid, NetemStats& out) {
  out.set_stream_id(in.stream_id);
  out.set_seq(in.seq);
  out.set_stamp_ns(in.stamp_ns);
  out.set_elapsed_ns(in.elapsed_ns);
  out.set_direction(!direction_valid                                ? LINK_DIRECTION_UNSPECIFIED
                    : in.direction == dds::NetemDirection::kForward ? LINK_FORWARD
                                                                    : LINK_BACKWARD);
  out.set_samples_in(in.samples_in);
  out.set_forwarded(in.forwarded);
  out.set_dropped(in.dropped);
  out.set_over_limit(in.over_limit);
  out.set_duplicated(in.duplicated);
  out.set_reordered(in.reordered);
  out.set_write_failures(in.write_failures);
  out.set_in_flight(in.in_flight);
  out.set_max_in_flight(in.max_in_flight);
  out.set_delay_count(in.delay_count);
  out.set_added_delay_p50_ms(in.added_delay_p50_ms);
  out.set_added_delay_p99_ms(in.added_delay_p99_ms);
  out.set_added_delay_max_ms(in.added_delay_max_ms);
  out.set_release_late_p99_us(in.release_late_p99_us);
  // Proto3 strings must be UTF-8; a cut at 256 bytes may split a character.
  out.set_spec(record_codec::valid_utf8(in.spec_text()));
}

}  // namespace ffteleop::view
