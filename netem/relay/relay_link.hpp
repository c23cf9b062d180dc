// One direction of the live relay (master → slave commands, or slave → master
// states) as pure logic: each arriving sample gets its fate from the
// impairment engine, its copies wait in the same ReleaseQueue as the offline
// NetemChannel, and release_due() hands out the copies due now. Unlike the
// NetemChannel it forwards every copy (duplicates and reordered ones too):
// the receiving DDS reader, not the link, keeps only the newest seq. No clocks,
// no DDS: the caller passes the time (CLOCK_MONOTONIC since the relay started)
// and does the writing, so it is tested in virtual time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

#include "netem/engine/delay_histogram.hpp"
#include "netem/engine/impairment_engine.hpp"
#include "netem/engine/release_queue.hpp"
#include "netem/engine/schedule.hpp"

namespace ffteleop::netem {

struct RelayLinkStats {
  EngineCounters engine;             // samples, dropped, over limit, duplicated, reordered, copies
  std::uint64_t forwarded = 0;       // copies handed to the writer
  std::uint64_t write_failures = 0;  // of those, the writer refused
  std::size_t max_in_flight = 0;     // most copies queued at once
  // Arrival → actual release: what the relay added (queueing included).
  DelayHistogram added_delay{10'000, 2'000'000'000};  // 10 µs bins over 2 s
  // Actual − scheduled release: the scheduler's lateness.
  DelayHistogram release_error{1'000, 20'000'000};  // 1 µs bins over 20 ms
};

template <typename Sample>
class RelayLink {
 public:
  RelayLink(ImpairmentEngine engine, std::size_t sample_size_bytes)
      : engine_(std::move(engine)), sample_size_bytes_(sample_size_bytes) {}

  // A sample taken from the upstream reader at `now_ns`.
  void arrive(std::int64_t now_ns, const Sample& sample) {
    const Decision decision = engine_.decide(now_ns, sample_size_bytes_, queue_.size());
    for (int i = 0; i < decision.copies; ++i) {
      queue_.push(decision.release_ns[static_cast<std::size_t>(i)], next_index_,
                  Pending{now_ns, sample});
    }
    ++next_index_;
    if (queue_.size() > stats_.max_in_flight) stats_.max_in_flight = queue_.size();
  }

  // kNoRelease when nothing waits.
  std::int64_t next_release_ns() const { return queue_.next_release_ns(); }

  // Calls `write(const Sample&) -> bool` for every copy due at `now_ns` (the
  // actual instant of release), in release order; returns how many.
  template <typename Write>
  std::size_t release_due(std::int64_t now_ns, Write&& write) {
    return queue_.release_due(now_ns, [&](QueuedCopy<Pending>&& copy) {
      ++stats_.forwarded;
      if (!write(copy.sample.sample)) ++stats_.write_failures;
      stats_.added_delay.add(now_ns - copy.sample.arrival_ns);
      stats_.release_error.add(now_ns - copy.release_ns);
    });
  }

  // A new spec or schedule at run time, as "tc qdisc change": a plain spec (a
  // schedule of one step at 0) switches the engine at once and keeps its rate
  // queue and order; a schedule of several steps replaces the engine, its
  // times counting from the relay's start like the first one's. Copies already
  // queued keep their release instants. Traces must be loaded.
  void change(const Schedule& schedule) {
    if (schedule.steps.size() == 1 && schedule.steps.front().at_ns == 0) {
      engine_.change(schedule.steps.front().spec);
    } else {
      retired_ = add(retired_, engine_.counters());
      engine_ = ImpairmentEngine(schedule);
    }
  }

  const ImpairmentSpec& spec() const { return engine_.spec(); }
  std::size_t in_flight() const { return queue_.size(); }

  const RelayLinkStats& stats() {
    stats_.engine = add(retired_, engine_.counters());
    return stats_;
  }

 private:
  struct Pending {
    std::int64_t arrival_ns = 0;
    Sample sample{};
  };

  static EngineCounters add(const EngineCounters& a, const EngineCounters& b) {
    EngineCounters sum;
    sum.samples = a.samples + b.samples;
    sum.dropped = a.dropped + b.dropped;
    sum.over_limit = a.over_limit + b.over_limit;
    sum.duplicated = a.duplicated + b.duplicated;
    sum.reordered = a.reordered + b.reordered;
    sum.copies = a.copies + b.copies;
    return sum;
  }

  ImpairmentEngine engine_;
  std::size_t sample_size_bytes_;
  ReleaseQueue<Pending> queue_;
  std::uint64_t next_index_ = 0;
  EngineCounters retired_;  // counters of engines replaced by change()
  RelayLinkStats stats_;
};

}  // namespace ffteleop::netem
