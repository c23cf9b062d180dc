#include "netem/engine/impairment_engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "netem/engine/trace_replay.hpp"

namespace ffteleop::netem {
namespace {

void check_trace(const ImpairmentSpec& spec) {
  if (!spec.trace) return;
  if (!spec.trace->data) {
    throw std::invalid_argument("netem: trace " + spec.trace->path +
                                " is not loaded (load_traces() reads it)");
  }
  if (spec.trace->data->samples.empty()) {
    throw std::invalid_argument("netem: trace " + spec.trace->path + " has no samples");
  }
}

// t + d for d >= 0, saturating at kLatestReleaseNs.
std::int64_t later(std::int64_t t, std::int64_t d) {
  constexpr std::int64_t kLatest = ImpairmentEngine::kLatestReleaseNs;
  return t >= kLatest - d ? kLatest : t + d;
}

}  // namespace

ImpairmentEngine::ImpairmentEngine(const ImpairmentSpec& spec) {
  check_trace(spec);
  apply(spec);
}

ImpairmentEngine::ImpairmentEngine(Schedule schedule) : schedule_(std::move(schedule)) {
  for (const ScheduleStep& step : schedule_.steps) check_trace(step.spec);
  apply(ImpairmentSpec{});
}

void ImpairmentEngine::change(const ImpairmentSpec& spec) {
  check_trace(spec);
  apply(spec);
}

void ImpairmentEngine::apply(const ImpairmentSpec& spec) {
  spec_ = spec;
  if (spec.seed) rng_.reseed(*spec.seed);
  delay_uniform_.reset(probability(spec.delay.correlation_pct), rng_);
  duplicate_uniform_.reset(probability(spec.duplicate.correlation_pct), rng_);
  reorder_uniform_.reset(probability(spec.reorder.correlation_pct), rng_);
  loss_.reset(spec.loss, rng_);
  duplicate_p_ = probability(spec.duplicate.duplicate_pct);
  reorder_p_ = probability(spec.reorder.reorder_pct);
  gap_ = reorder_p_ > 0.0 ? std::max<std::uint32_t>(spec.reorder.gap, 1) : 0;
  delayed_in_a_row_ = 0;
  slot_next_ns_ = kNever;
  slot_packets_left_ = 0;
  slot_bytes_left_ = 0;
  trace_row_ = 0;
}

Decision ImpairmentEngine::decide(std::int64_t now_ns, std::size_t size_bytes, std::size_t queued) {
  while (next_step_ < schedule_.steps.size() && now_ns >= schedule_.steps[next_step_].at_ns) {
    apply(schedule_.steps[next_step_++].spec);
  }
  ++counters_.samples;

  // As the kernel: no random number for a duplicate probability of 0.
  const bool duplicate = duplicate_p_ > 0.0 && duplicate_uniform_.next(rng_) < duplicate_p_;
  bool keep_first = true;
  bool keep_second = false;
  const std::int64_t* trace_delay = nullptr;
  if (spec_.trace) {
    const TraceSample& row = spec_.trace->data->samples[trace_row_];
    trace_row_ = (trace_row_ + 1) % spec_.trace->data->samples.size();
    keep_first = !row.lost;
    keep_second = keep_first && duplicate;
    trace_delay = &row.delay_ns;
  } else {
    int count = duplicate ? 2 : 1;
    if (loss_.lost(rng_)) --count;
    keep_first = count > 0;
    keep_second = count == 2 && !loss_.lost(rng_);
  }

  Decision decision;
  if (!keep_first) {
    decision.drop = true;
    ++counters_.dropped;
    return decision;
  }
  // sch_netem.c: a full queue drops the sample and its duplicate; the
  // duplicate, enqueued after it, meets the limit once more.
  if (queued >= spec_.limit) {
    decision.drop = true;
    decision.over_limit = keep_second ? 2 : 1;
    counters_.over_limit += static_cast<std::uint64_t>(decision.over_limit);
    return decision;
  }
  if (keep_second && queued + 1 >= spec_.limit) {
    keep_second = false;
    decision.over_limit = 1;
    ++counters_.over_limit;
  }
  const std::int64_t latest_before = latest_release_ns_;
  decision.release_ns[decision.copies++] = schedule_copy(now_ns, size_bytes, trace_delay);
  if (keep_second) {
    decision.release_ns[decision.copies++] = schedule_copy(now_ns, size_bytes, trace_delay);
    ++counters_.duplicated;
  }
  counters_.copies += static_cast<std::uint64_t>(decision.copies);
  for (int i = 0; i < decision.copies; ++i) {
    if (decision.release_ns[static_cast<std::size_t>(i)] < latest_before) {
      decision.reordered = true;
    }
  }
  if (decision.reordered) ++counters_.reordered;
  return decision;
}

std::int64_t ImpairmentEngine::schedule_copy(std::int64_t now_ns, std::size_t size_bytes,
                                             const std::int64_t* trace_delay_ns) {
  std::int64_t release = now_ns;
  // sch_netem.c: delayed unless reordering is on, the gap has been served and
  // the (correlated) draw says "send now".
  const bool at_once =
      gap_ > 0 && delayed_in_a_row_ + 1 >= gap_ && reorder_uniform_.next(rng_) < reorder_p_;
  if (at_once) {
    delayed_in_a_row_ = 0;
  } else {
    ++delayed_in_a_row_;
    const std::int64_t delay =
        std::max<std::int64_t>(0, trace_delay_ns != nullptr ? *trace_delay_ns : draw_delay());
    if (spec_.rate.bits_per_second > 0) {
      link_free_ns_ = later(std::max(now_ns, link_free_ns_), transmission_ns(size_bytes));
      release = link_free_ns_;
    }
    release = later(release, delay);
  }
  if (spec_.slot) release = std::min(slotted(release, size_bytes), kLatestReleaseNs);
  if (spec_.reorder_policy == ReorderPolicy::kFifo) release = std::max(release, latest_release_ns_);
  latest_release_ns_ = std::max(latest_release_ns_, release);
  return release;
}

std::int64_t ImpairmentEngine::draw_delay() {
  const DelaySpec& d = spec_.delay;
  if (d.jitter_ns == 0) return d.delay_ns;  // as tabledist(): no draw without jitter
  const double t = distribution_quantile(d.distribution, delay_uniform_.next(rng_));
  return d.delay_ns + std::llround(static_cast<double>(d.jitter_ns) * t);
}

std::int64_t ImpairmentEngine::transmission_ns(std::size_t size_bytes) const {
  // packet_time_ns() of sch_netem.c: overhead first, then whole cells.
  const RateSpec& r = spec_.rate;
  constexpr std::int64_t kMaxBytes = std::int64_t{1} << 30;  // keeps bytes * 8e9 in 64 bits
  std::int64_t bytes =
      static_cast<std::int64_t>(std::min<std::size_t>(size_bytes, kMaxBytes)) + r.packet_overhead;
  if (r.cell_size > 0) {
    const std::int64_t cell = r.cell_size;
    const std::int64_t cells = bytes <= 0 ? 0 : (bytes + cell - 1) / cell;
    bytes = cells * (cell + r.cell_overhead);
  }
  bytes = std::clamp<std::int64_t>(bytes, 0, kMaxBytes);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(bytes) * 8'000'000'000ULL /
                                   r.bits_per_second);
}

std::int64_t ImpairmentEngine::slotted(std::int64_t ready_ns, std::size_t size_bytes) {
  if (slot_next_ns_ < ready_ns) open_slot(ready_ns);
  const std::int64_t release = slot_next_ns_;
  slot_packets_left_ -= std::min<std::uint64_t>(slot_packets_left_, 1);
  slot_bytes_left_ -= std::min<std::uint64_t>(slot_bytes_left_, size_bytes);
  if (slot_packets_left_ == 0 || slot_bytes_left_ == 0) open_slot(release);
  return release;
}

void ImpairmentEngine::open_slot(std::int64_t from_ns) {
  const SlotSpec& s = *spec_.slot;
  const double span = static_cast<double>(s.max_delay_ns - s.min_delay_ns);
  slot_next_ns_ =
      later(later(from_ns, s.min_delay_ns), static_cast<std::int64_t>(rng_.uniform() * span));
  constexpr std::uint64_t kUnlimited = std::numeric_limits<std::uint64_t>::max();
  slot_packets_left_ = s.max_packets > 0 ? s.max_packets : kUnlimited;
  slot_bytes_left_ = s.max_bytes > 0 ? s.max_bytes : kUnlimited;
}

}  // namespace ffteleop::netem
