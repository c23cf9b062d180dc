#include "netem/relay/relay_stats.hpp"

#include <cstdio>
#include <limits>
#include <optional>

namespace ffteleop::netem {
namespace {

std::string number(std::optional<double> value, double scale) {
  if (!value) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", *value * scale);
  return buf;
}

std::optional<double> as_double(std::optional<std::int64_t> v) {
  if (!v) return std::nullopt;
  return static_cast<double>(*v);
}

// p50/p99/max/mean of a histogram in `unit` (1e-6: ms, 1e-3: µs).
struct Summary {
  std::string p50, p99, max, mean;
};
Summary summarize(const DelayHistogram& h, double scale) {
  return {number(as_double(h.quantile_ns(0.5)), scale),
          number(as_double(h.quantile_ns(0.99)), scale), number(as_double(h.max_ns()), scale),
          number(h.mean_ns(), scale)};
}

double scaled_or_nan(std::optional<std::int64_t> v, double scale) {
  return v ? static_cast<double>(*v) * scale : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::string stats_line(const std::string& direction, const RelayLinkStats& s,
                       std::size_t in_flight) {
  const Summary added = summarize(s.added_delay, 1e-6);
  const Summary late = summarize(s.release_error, 1e-3);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: %llu in, %llu out, %llu dropped, %llu over limit, %llu duplicated, %llu "
                "reordered, %zu in flight, %llu write failures | added delay p50 %s ms p99 %s ms "
                "max %s ms | release late p50 %s us p99 %s us max %s us",
                direction.c_str(), static_cast<unsigned long long>(s.engine.samples),
                static_cast<unsigned long long>(s.forwarded),
                static_cast<unsigned long long>(s.engine.dropped),
                static_cast<unsigned long long>(s.engine.over_limit),
                static_cast<unsigned long long>(s.engine.duplicated),
                static_cast<unsigned long long>(s.engine.reordered), in_flight,
                static_cast<unsigned long long>(s.write_failures), added.p50.c_str(),
                added.p99.c_str(), added.max.c_str(), late.p50.c_str(), late.p99.c_str(),
                late.max.c_str());
  return buf;
}

std::string stats_json(const RelayLinkStats& s, std::size_t in_flight) {
  const Summary added = summarize(s.added_delay, 1e-6);
  const Summary late = summarize(s.release_error, 1e-3);
  auto count = [](std::uint64_t v) { return std::to_string(v); };
  return "{\"samples\": " + count(s.engine.samples) + ", \"forwarded\": " + count(s.forwarded) +
         ", \"dropped\": " + count(s.engine.dropped) +
         ", \"over_limit\": " + count(s.engine.over_limit) +
         ", \"duplicated\": " + count(s.engine.duplicated) +
         ", \"reordered\": " + count(s.engine.reordered) +
         ", \"write_failures\": " + count(s.write_failures) +
         ", \"in_flight\": " + count(in_flight) + ", \"max_in_flight\": " + count(s.max_in_flight) +
         ", \"added_delay_ms\": {\"p50\": " + added.p50 + ", \"p99\": " + added.p99 +
         ", \"max\": " + added.max + ", \"mean\": " + added.mean +
         "}, \"release_error_us\": {\"p50\": " + late.p50 + ", \"p99\": " + late.p99 +
         ", \"max\": " + late.max + ", \"mean\": " + late.mean +
         ", \"count\": " + count(s.release_error.count()) + "}}";
}

void fill_stats_sample(const RelayLinkStats& s, std::size_t in_flight, dds::NetemStatsSample& out) {
  out.samples_in = s.engine.samples;
  out.forwarded = s.forwarded;
  out.dropped = s.engine.dropped;
  out.over_limit = s.engine.over_limit;
  out.duplicated = s.engine.duplicated;
  out.reordered = s.engine.reordered;
  out.write_failures = s.write_failures;
  out.in_flight = in_flight;
  out.max_in_flight = s.max_in_flight;
  out.delay_count = s.added_delay.count();
  out.added_delay_p50_ms = scaled_or_nan(s.added_delay.quantile_ns(0.5), 1e-6);
  out.added_delay_p99_ms = scaled_or_nan(s.added_delay.quantile_ns(0.99), 1e-6);
  out.added_delay_max_ms = scaled_or_nan(s.added_delay.max_ns(), 1e-6);
  out.release_late_p99_us = scaled_or_nan(s.release_error.quantile_ns(0.99), 1e-3);
}

}  // namespace ffteleop::netem
