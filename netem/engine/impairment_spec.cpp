#include "netem/engine/impairment_spec.hpp"

#include <charconv>
#include <system_error>

namespace ffteleop::netem {
namespace {

// The shortest text that reads back as the same double (std::to_chars' guarantee).
std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string pct(double value) { return format_number(value) + "%"; }

std::string format_rate(std::uint64_t bits) {
  static constexpr struct {
    std::uint64_t scale;
    const char* unit;
  } kUnits[] = {
      {1'000'000'000'000, "tbit"}, {1'000'000'000, "gbit"}, {1'000'000, "mbit"}, {1'000, "kbit"}};
  for (const auto& u : kUnits) {
    if (bits % u.scale == 0) return std::to_string(bits / u.scale) + u.unit;
  }
  return std::to_string(bits) + "bit";
}

void append(std::string& out, const std::string& clause) {
  if (clause.empty()) return;
  if (!out.empty()) out += ' ';
  out += clause;
}

std::string loss_clause(const LossSpec& loss) {
  if (const auto* random = std::get_if<RandomLoss>(&loss)) {
    std::string out = "loss random " + pct(random->loss_pct);
    if (random->correlation_pct != 0.0) out += " " + pct(random->correlation_pct);
    return out;
  }
  if (const auto* state = std::get_if<StateLoss>(&loss)) {
    return "loss state " + pct(state->p13_pct) + " " + pct(state->p31_pct) + " " +
           pct(state->p32_pct) + " " + pct(state->p23_pct) + " " + pct(state->p14_pct);
  }
  if (const auto* ge = std::get_if<GilbertElliottLoss>(&loss)) {
    return "loss gemodel " + pct(ge->p_pct) + " " + pct(ge->r_pct) + " " +
           pct(ge->one_minus_h_pct) + " " + pct(ge->one_minus_k_pct);
  }
  return "";
}

}  // namespace

std::string format_time(std::int64_t ns) {
  if (ns % 1'000'000'000 == 0 && ns != 0) return std::to_string(ns / 1'000'000'000) + "s";
  if (ns % 1'000'000 == 0 && ns != 0) return std::to_string(ns / 1'000'000) + "ms";
  if (ns % 1'000 == 0) return std::to_string(ns / 1'000) + "us";
  return std::to_string(ns) + "ns";
}

bool is_identity(const ImpairmentSpec& spec) {
  ImpairmentSpec identity;
  identity.seed = spec.seed;  // a seed alone changes nothing
  identity.reorder_policy = spec.reorder_policy;
  identity.limit = spec.limit;
  return spec == identity;
}

std::string to_string(const ImpairmentSpec& spec) {
  std::string out;
  const DelaySpec& d = spec.delay;
  if (d.delay_ns != 0 || d.jitter_ns != 0 || d.correlation_pct != 0.0) {
    std::string clause = "delay " + format_time(d.delay_ns);
    if (d.jitter_ns != 0 || d.correlation_pct != 0.0) clause += " " + format_time(d.jitter_ns);
    if (d.correlation_pct != 0.0) clause += " " + pct(d.correlation_pct);
    append(out, clause);
  }
  if (d.distribution != DelayDistribution::kUniform) {
    append(out, "distribution " + std::string(distribution_name(d.distribution)));
  }
  append(out, loss_clause(spec.loss));
  if (spec.duplicate.duplicate_pct != 0.0 || spec.duplicate.correlation_pct != 0.0) {
    std::string clause = "duplicate " + pct(spec.duplicate.duplicate_pct);
    if (spec.duplicate.correlation_pct != 0.0) clause += " " + pct(spec.duplicate.correlation_pct);
    append(out, clause);
  }
  const ReorderSpec& r = spec.reorder;
  if (r.reorder_pct != 0.0 || r.correlation_pct != 0.0) {
    std::string clause = "reorder " + pct(r.reorder_pct);
    if (r.correlation_pct != 0.0) clause += " " + pct(r.correlation_pct);
    append(out, clause);
  }
  if (r.gap != 0) append(out, "gap " + std::to_string(r.gap));
  const RateSpec& rate = spec.rate;
  if (rate.bits_per_second != 0) {
    std::string clause = "rate " + format_rate(rate.bits_per_second);
    // The optional numbers are positional: write up to the last non-zero one.
    if (rate.packet_overhead != 0 || rate.cell_size != 0 || rate.cell_overhead != 0) {
      clause += " " + std::to_string(rate.packet_overhead);
    }
    if (rate.cell_size != 0 || rate.cell_overhead != 0) {
      clause += " " + std::to_string(rate.cell_size);
    }
    if (rate.cell_overhead != 0) clause += " " + std::to_string(rate.cell_overhead);
    append(out, clause);
  }
  if (spec.slot) {
    std::string clause =
        "slot " + format_time(spec.slot->min_delay_ns) + " " + format_time(spec.slot->max_delay_ns);
    if (spec.slot->max_packets != 0) clause += " packets " + std::to_string(spec.slot->max_packets);
    if (spec.slot->max_bytes != 0) clause += " bytes " + std::to_string(spec.slot->max_bytes);
    append(out, clause);
  }
  if (spec.trace) append(out, "trace " + spec.trace->path);
  if (spec.reorder_policy == ReorderPolicy::kFifo) append(out, "reorder-policy fifo");
  if (spec.limit != kDefaultLimit) append(out, "limit " + std::to_string(spec.limit));
  if (spec.seed) append(out, "seed " + std::to_string(*spec.seed));
  return out;
}

}  // namespace ffteleop::netem
