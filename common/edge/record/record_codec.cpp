#include "common/edge/record/record_codec.hpp"

#include <google/protobuf/io/coded_stream.h>

#include <array>
#include <cassert>
#include <cstdio>

namespace ffteleop::record_codec {

namespace {

using google::protobuf::io::CodedOutputStream;

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82f63b78u : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

std::uint32_t read_le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

// Length of the valid UTF-8 sequence at the start of `s`, or 0 (RFC 3629:
// no overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t utf8_sequence_length(std::string_view s) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char b0 = byte(0);
  if (b0 < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte
  if (b0 >= 0xc2 && b0 <= 0xdf) {
    n = 2;
  } else if (b0 >= 0xe0 && b0 <= 0xef) {
    n = 3;
    if (b0 == 0xe0) lo = 0xa0;
    if (b0 == 0xed) hi = 0x9f;
  } else if (b0 >= 0xf0 && b0 <= 0xf4) {
    n = 4;
    if (b0 == 0xf0) lo = 0x90;
    if (b0 == 0xf4) hi = 0x8f;
  } else {
    return 0;
  }
  if (s.size() < n || byte(1) < lo || byte(1) > hi) return 0;
  for (std::size_t i = 2; i < n; ++i) {
    if ((byte(i) & 0xc0) != 0x80) return 0;
  }
  return n;
}

void to_proto(const ForceCommand& c, record::ForceCommand& out) {
  out.set_seq(c.seq);
  out.set_stamp_ns(c.stamp_ns);
  out.set_force_n(c.force_n);
  out.set_force_dot_nps(c.force_dot_nps);
  out.set_force_ddot_nps2(c.force_ddot_nps2);
  out.set_phase(static_cast<record::OperatorPhase>(c.phase));
  out.set_stream_id(c.stream_id);
  out.set_energy_in_j(c.energy_in_j);
  out.set_wave_sqrt_w(c.wave_sqrt_w);
}

void to_proto(const SlaveState& s, record::SlaveState& out) {
  out.set_seq(s.seq);
  out.set_stamp_ns(s.stamp_ns);
  out.set_command_seq(s.command_seq);
  out.set_command_stamp_ns(s.command_stamp_ns);
  out.set_position_m(s.position_m);
  out.set_velocity_mps(s.velocity_mps);
  out.set_acceleration_mps2(s.acceleration_mps2);
  out.set_measured_force_n(s.measured_force_n);
  out.set_control_force_n(s.control_force_n);
  out.set_desired_force_n(s.desired_force_n);
  out.set_status(static_cast<record::SlaveStatus>(s.status));
  out.set_stream_id(s.stream_id);
  out.set_energy_in_j(s.energy_in_j);
  out.set_wave_sqrt_w(s.wave_sqrt_w);
}

ForceCommand from_proto(const record::ForceCommand& c) {
  ForceCommand out;
  out.seq = c.seq();
  out.stamp_ns = c.stamp_ns();
  out.force_n = c.force_n();
  out.force_dot_nps = c.force_dot_nps();
  out.force_ddot_nps2 = c.force_ddot_nps2();
  out.phase = static_cast<OperatorPhase>(c.phase());
  out.stream_id = c.stream_id();
  out.energy_in_j = c.energy_in_j();
  out.wave_sqrt_w = c.wave_sqrt_w();
  return out;
}

SlaveState from_proto(const record::SlaveState& s) {
  SlaveState out;
  out.seq = s.seq();
  out.stamp_ns = s.stamp_ns();
  out.command_seq = s.command_seq();
  out.command_stamp_ns = s.command_stamp_ns();
  out.position_m = s.position_m();
  out.velocity_mps = s.velocity_mps();
  out.acceleration_mps2 = s.acceleration_mps2();
  out.measured_force_n = s.measured_force_n();
  out.control_force_n = s.control_force_n();
  out.desired_force_n = s.desired_force_n();
  out.status = static_cast<SlaveStatus>(s.status());
  out.stream_id = s.stream_id();
  out.energy_in_j = s.energy_in_j();
  out.wave_sqrt_w = s.wave_sqrt_w();
  return out;
}

}  // namespace

std::uint32_t crc32c(const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i) c = kCrcTable[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

void append_record(const record::Record& record, std::string& out) {
  assert(record.crc32c() == 0);
  const std::size_t body = record.ByteSizeLong();
  const auto length = static_cast<std::uint32_t>(body + kCrcTrailerBytes);
  std::uint8_t prefix[5];  // a 32-bit varint takes at most 5 bytes
  const std::size_t prefix_size =
      static_cast<std::size_t>(CodedOutputStream::WriteVarint32ToArray(length, prefix) - prefix);
  const std::size_t start = out.size();
  out.resize(start + prefix_size + length);
  auto* p = reinterpret_cast<std::uint8_t*>(out.data() + start);
  std::copy(prefix, prefix + prefix_size, p);
  p += prefix_size;
  record.SerializeWithCachedSizesToArray(p);
  const std::uint32_t crc = crc32c(p, body);
  p[body] = kCrcTag;
  CodedOutputStream::WriteLittleEndian32ToArray(crc, p + body + 1);
}

std::optional<std::string> checksum_problem(const std::uint8_t* payload, std::size_t size) {
  if (size < kCrcTrailerBytes || payload[size - kCrcTrailerBytes] != kCrcTag) {
    return "no checksum at the end of the record";
  }
  const std::size_t body = size - kCrcTrailerBytes;
  const std::uint32_t stored = read_le32(payload + body + 1);
  const std::uint32_t computed = crc32c(payload, body);
  if (stored == computed) return std::nullopt;
  char buf[96];
  std::snprintf(buf, sizeof buf, "checksum mismatch (stored %08x, computed %08x)", stored,
                computed);
  return std::string(buf);
}

std::string valid_utf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  while (!text.empty()) {
    const std::size_t n = utf8_sequence_length(text);
    if (n == 0) {
      out += "\xef\xbf\xbd";  // U+FFFD REPLACEMENT CHARACTER
      text.remove_prefix(1);
    } else {
      out.append(text.substr(0, n));
      text.remove_prefix(n);
    }
  }
  return out;
}

void to_proto(const RecordingHeader& h, record::Header& out) {
  out.set_magic(std::string(kRecordingMagic));
  out.set_format_version(kRecordingFormatVersion);
  out.set_role(valid_utf8(h.role));
  out.set_controller(valid_utf8(h.controller));
  out.set_scenario_text(valid_utf8(h.scenario_text));
  out.set_ffteleop_version(valid_utf8(h.ffteleop_version));
  out.set_host(valid_utf8(h.host));
  out.set_pid(h.pid);
  out.set_start_realtime_ns(h.start_realtime_ns);
  out.set_loop_period_ns(h.loop_period_ns);
  out.set_command_line(valid_utf8(h.command_line));
  for (const std::string& arg : h.argv) out.add_argv(valid_utf8(arg));
  for (const std::string& name : h.diagnostic_names) out.add_diagnostic_names(valid_utf8(name));
  for (const std::string& unit : h.diagnostic_units) out.add_diagnostic_units(valid_utf8(unit));
}

void to_proto(const SentCommandEntry& e, record::CommandSent& out) {
  to_proto(e.command, *out.mutable_command());
  out.set_send_stamp_ns(e.send_stamp_ns);
}

void to_proto(const ReceivedCommandEntry& e, record::CommandReceived& out) {
  to_proto(e.command, *out.mutable_command());
  out.set_source_stamp_ns(e.source_stamp_ns);
  out.set_reception_stamp_ns(e.reception_stamp_ns);
  out.set_accepted(e.accepted);
  out.set_reject_reason(static_cast<record::RejectReason>(e.reject_reason));
}

void to_proto(const SentStateEntry& e, record::StateSent& out) {
  to_proto(e.state, *out.mutable_state());
}

void to_proto(const ReceivedStateEntry& e, record::StateReceived& out) {
  to_proto(e.state, *out.mutable_state());
  out.set_source_stamp_ns(e.source_stamp_ns);
  out.set_reception_stamp_ns(e.reception_stamp_ns);
  out.set_accepted(e.accepted);
  out.set_reject_reason(static_cast<record::RejectReason>(e.reject_reason));
}

void to_proto(const SlaveStepEntry& e, record::SlaveStep& out) {
  out.set_stamp_ns(e.stamp_ns);
  out.set_position_m(e.out.position_m);
  out.set_velocity_mps(e.out.velocity_mps);
  out.set_acceleration_mps2(e.out.acceleration_mps2);
  out.set_measured_force_n(e.out.measured_force_n);
  out.set_control_force_n(e.out.control_force_n);
  out.set_control_force_dot_nps(e.out.control_force_dot_nps);
  out.set_desired_force_n(e.out.desired.force_n);
  out.set_desired_force_dot_nps(e.out.desired.force_dot_nps);
  out.set_desired_force_ddot_nps2(e.out.desired.force_ddot_nps2);
  to_proto(e.applied, *out.mutable_applied());
  out.set_status(static_cast<record::SlaveStatus>(e.status));
  out.set_hold_factor(e.hold_factor);
  for (const double v : e.diagnostics.view()) out.add_diagnostic_values(v);
  out.set_monotonic_ns(e.monotonic_ns);
  const PortEnergy& p = e.port_energy;
  // Not written when all 0 (no passivity layer): the record stays as small as before.
  if (p.in_j != 0.0 || p.out_j != 0.0 || p.dissipated_j != 0.0 || p.observed_j != 0.0 ||
      p.correction != 0.0) {
    record::PortEnergy& m = *out.mutable_port_energy();
    m.set_in_j(p.in_j);
    m.set_out_j(p.out_j);
    m.set_dissipated_j(p.dissipated_j);
    m.set_observed_j(p.observed_j);
    m.set_correction(p.correction);
  }
}

void to_proto(std::int64_t stamp_ns, EventKind kind, double value, std::string_view detail,
              record::Event& out) {
  out.set_stamp_ns(stamp_ns);
  out.set_kind(static_cast<record::EventKind>(kind));
  out.set_value(value);
  out.set_detail(valid_utf8(detail));
}

void to_proto(const EventEntry& e, record::Event& out) {
  to_proto(e.stamp_ns, e.kind, e.value, e.detail, out);
}

void to_proto(const RecordBody& body, record::Record& out) {
  out.Clear();
  std::visit(
      [&out](const auto& e) {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, SentCommandEntry>) {
          to_proto(e, *out.mutable_command_sent());
        } else if constexpr (std::is_same_v<T, ReceivedCommandEntry>) {
          to_proto(e, *out.mutable_command_received());
        } else if constexpr (std::is_same_v<T, SentStateEntry>) {
          to_proto(e, *out.mutable_state_sent());
        } else if constexpr (std::is_same_v<T, ReceivedStateEntry>) {
          to_proto(e, *out.mutable_state_received());
        } else if constexpr (std::is_same_v<T, SlaveStepEntry>) {
          to_proto(e, *out.mutable_slave_step());
        } else {
          static_assert(std::is_same_v<T, EventEntry>);
          to_proto(e, *out.mutable_event());
        }
      },
      body);
}

RecordingHeader from_proto(const record::Header& h) {
  RecordingHeader out;
  out.role = h.role();
  out.controller = h.controller();
  out.scenario_text = h.scenario_text();
  out.ffteleop_version = h.ffteleop_version();
  out.host = h.host();
  out.pid = h.pid();
  out.start_realtime_ns = h.start_realtime_ns();
  out.loop_period_ns = h.loop_period_ns();
  out.command_line = h.command_line();
  out.argv.assign(h.argv().begin(), h.argv().end());
  out.diagnostic_names.assign(h.diagnostic_names().begin(), h.diagnostic_names().end());
  out.diagnostic_units.assign(h.diagnostic_units().begin(), h.diagnostic_units().end());
  out.format_version = h.format_version();
  return out;
}

std::optional<RecordBody> body_from_proto(const record::Record& r) {
  switch (r.body_case()) {
    case record::Record::kCommandSent:
      return SentCommandEntry{from_proto(r.command_sent().command()),
                              r.command_sent().send_stamp_ns()};
    case record::Record::kCommandReceived: {
      const record::CommandReceived& m = r.command_received();
      return ReceivedCommandEntry{from_proto(m.command()), m.source_stamp_ns(),
                                  m.reception_stamp_ns(), m.accepted(),
                                  static_cast<RejectReason>(m.reject_reason())};
    }
    case record::Record::kStateSent:
      return SentStateEntry{from_proto(r.state_sent().state())};
    case record::Record::kStateReceived: {
      const record::StateReceived& m = r.state_received();
      return ReceivedStateEntry{from_proto(m.state()), m.source_stamp_ns(), m.reception_stamp_ns(),
                                m.accepted(), static_cast<RejectReason>(m.reject_reason())};
    }
    case record::Record::kSlaveStep: {
      const record::SlaveStep& m = r.slave_step();
      SlaveStepEntry e;
      e.stamp_ns = m.stamp_ns();
      e.out.position_m = m.position_m();
      e.out.velocity_mps = m.velocity_mps();
      e.out.acceleration_mps2 = m.acceleration_mps2();
      e.out.measured_force_n = m.measured_force_n();
      e.out.control_force_n = m.control_force_n();
      e.out.control_force_dot_nps = m.control_force_dot_nps();
      e.out.desired.force_n = m.desired_force_n();
      e.out.desired.force_dot_nps = m.desired_force_dot_nps();
      e.out.desired.force_ddot_nps2 = m.desired_force_ddot_nps2();
      e.applied = from_proto(m.applied());
      e.status = static_cast<SlaveStatus>(m.status());
      e.hold_factor = m.hold_factor();
      e.monotonic_ns = m.monotonic_ns();
      const record::PortEnergy& p = m.port_energy();  // all 0 when absent
      e.port_energy = {p.in_j(), p.out_j(), p.dissipated_j(), p.observed_j(), p.correction()};
      if (m.diagnostic_values_size() > 0) {
        e.diagnostics.assign(
            {m.diagnostic_values().data(), static_cast<std::size_t>(m.diagnostic_values_size())});
      } else if (m.has_diagnostics()) {  // a recording from before per-controller diagnostics
        const record::LegacyDiagnostics& d = m.diagnostics();
        const double legacy[] = {d.s(),     d.z(),          d.alpha_n(),
                                 d.p_hat(), d.w_eps_norm(), d.w_alpha_norm()};
        e.diagnostics.assign(legacy);
        e.diagnostics.legacy = true;
      }
      return e;
    }
    case record::Record::kEvent:
      return EventEntry{r.event().stamp_ns(), static_cast<EventKind>(r.event().kind()),
                        r.event().value(), r.event().detail()};
    case record::Record::kHeader:
    case record::Record::BODY_NOT_SET:
      break;
  }
  return std::nullopt;
}

}  // namespace ffteleop::record_codec
