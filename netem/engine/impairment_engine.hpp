// Per-sample impairment decisions: what Linux netem would do to a packet,
// decided when the sample arrives. Pure and deterministic: no clocks, no
// threads, no I/O; the caller passes the time (virtual or real, any origin the
// schedule agrees with) and the same seed gives the same decisions.
//
// Per sample, in sch_netem.c's order:
//  1. duplicate: a second copy with the duplicate probability;
//  2. loss: the loss model removes one copy (so "duplicate 100% loss 100%"
//     still delivers one copy, as in the kernel); a surviving duplicate then
//     meets the loss model once more, as the kernel's clone re-enters the qdisc.
//     With a trace, the row's `lost` decides alone and drops every copy;
//  3. for each copy, reorder: with reorder P [gap N], once N-1 copies in a row
//     have been delayed, each further copy is sent at once (released at `now`,
//     ahead of the queue) with probability P, which restarts the count; without
//     gap, N = 1: every copy is sent at once with probability P. Copies sent at
//     once skip the delay and the rate;
//  4. otherwise delay: delay + jitter * t (distributions.hpp), negative delays
//     clamped to 0, or the trace row's delay;
//  5. rate: the copy is serialized behind the earlier ones on a link of that
//     rate, S bytes (+ overhead, in cells if given) taking S * 8 / rate:
//     link_free = max(now, link_free) + tx;  release = link_free + delay.
//     (The kernel adds the delay before the rate queue; we put it after, which
//     is what a serializing link followed by a path does, and jitter may then
//     still reorder.)
//  6. slot: releases happen in slots. When a copy is ready after the current
//     slot time, the next slot opens a uniform [MIN, MAX) later; ready copies
//     leave at the slot time; after `packets` copies or `bytes` bytes the next
//     slot is drawn. Simplified from the kernel: slots are assigned in send
//     order, not in the order copies become ready;
//  7. reorder-policy netem (the default) keeps each copy's own release time, so
//     jitter can reorder, as in Linux; fifo releases no copy before one sent
//     earlier: release = max(release, latest earlier release).
//
// Between 2 and 3, limit: a copy is dropped when `queued` (the copies the
// caller's queue holds, those of this sample decided before it included)
// has reached the limit, as sch_netem.c does before it computes a delay; so a
// dropped copy changes no rate queue, reorder count or slot.
//
// Release instants saturate at kLatestReleaseNs (about 146 years): a huge
// rate overhead or slot adds no further, and never overflows.
//
// A switch of spec (a schedule step or change()) works like "tc qdisc change":
// correlations, loss model, reorder count, slot and trace position start
// afresh, and the random stream is re-seeded if the new spec has a seed (it
// continues otherwise); the rate queue and the order kept by fifo carry over.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "netem/engine/impairment_spec.hpp"
#include "netem/engine/loss_models.hpp"
#include "netem/engine/random.hpp"
#include "netem/engine/schedule.hpp"

namespace ffteleop::netem {

struct Decision {
  bool drop = false;                         // no copy is delivered (copies == 0)
  int copies = 0;                            // 0, 1, or 2 with a duplicate
  int over_limit = 0;                        // copies dropped because the queue was full
  std::array<std::int64_t, 2> release_ns{};  // when each copy leaves, for [0, copies)
  bool reordered = false;                    // a copy leaves before an earlier-sent sample
};

struct EngineCounters {
  std::uint64_t samples = 0;     // decide() calls
  std::uint64_t dropped = 0;     // samples the loss model (or trace) removed
  std::uint64_t over_limit = 0;  // copies dropped by the limit (not in `dropped`)
  std::uint64_t duplicated = 0;  // samples with two copies
  std::uint64_t reordered = 0;   // samples released before an earlier one
  std::uint64_t copies = 0;      // copies scheduled
};

class ImpairmentEngine {
 public:
  // The seed when the spec gives none.
  static constexpr std::uint64_t kDefaultSeed = 1;

  // One spec from the start. Throws std::invalid_argument if it names a trace
  // that load_traces() has not loaded (or that is empty).
  explicit ImpairmentEngine(const ImpairmentSpec& spec = {});

  // A schedule: no impairment before its first step. Same check on every step.
  explicit ImpairmentEngine(Schedule schedule);

  // Latest release instant: far beyond any run, and a relay's start time
  // plus it still fits in 64 bits.
  static constexpr std::int64_t kLatestReleaseNs = std::int64_t{1} << 62;

  // `now_ns` should not decrease from call to call; `queued` is how many
  // copies wait in the caller's queue now (0 for a caller that holds none).
  Decision decide(std::int64_t now_ns, std::size_t size_bytes, std::size_t queued = 0);

  // Switches to `spec` at once, as "tc qdisc change" (see above); a schedule's
  // later steps still take over at their times.
  void change(const ImpairmentSpec& spec);

  const ImpairmentSpec& spec() const { return spec_; }
  const EngineCounters& counters() const { return counters_; }

 private:
  void apply(const ImpairmentSpec& spec);
  std::int64_t schedule_copy(std::int64_t now_ns, std::size_t size_bytes,
                             const std::int64_t* trace_delay_ns);
  std::int64_t draw_delay();
  std::int64_t transmission_ns(std::size_t size_bytes) const;
  std::int64_t slotted(std::int64_t ready_ns, std::size_t size_bytes);
  void open_slot(std::int64_t from_ns);

  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();

  Schedule schedule_;
  std::size_t next_step_ = 0;
  ImpairmentSpec spec_;
  Rng rng_{kDefaultSeed};

  // From the active spec.
  CorrelatedUniform delay_uniform_;
  CorrelatedUniform duplicate_uniform_;
  CorrelatedUniform reorder_uniform_;
  LossModel loss_;
  double duplicate_p_ = 0.0;
  double reorder_p_ = 0.0;
  std::uint32_t gap_ = 0;  // 0: no reordering
  std::uint32_t delayed_in_a_row_ = 0;
  std::int64_t slot_next_ns_ = 0;
  std::uint64_t slot_packets_left_ = 0;
  std::uint64_t slot_bytes_left_ = 0;
  std::size_t trace_row_ = 0;

  // Kept across spec switches.
  std::int64_t link_free_ns_ = kNever;
  std::int64_t latest_release_ns_ = kNever;

  EngineCounters counters_;
};

}  // namespace ffteleop::netem
