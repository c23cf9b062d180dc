// A Channel<Sample> (common/core/sim/channel.hpp) through the impairment engine, for
// the offline simulator: each sent sample gets its fate from the engine, its
// copies wait in a ReleaseQueue, and receive() acts as a DDS
// KEEP_LAST 1 reader that acts on the newest seq (docs/interfaces.md):
//
//  * of the copies released by `now`, only the one sent last (highest send
//    index) is returned; the others are dropped as superseded, as the reader's
//    single history slot would have been overwritten;
//  * a released copy that is not newer than the last one returned (an older
//    sample overtaken by jitter or reorder, or the second copy of a
//    duplicate) is dropped as stale, as a reader on the newest seq drops it.
//
// So receive() never goes back in send order and never returns a dropped
// sample. Every released copy is counted once: forwarded = delivered +
// superseded + stale.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "common/core/sim/channel.hpp"
#include "netem/engine/impairment_engine.hpp"
#include "netem/engine/release_queue.hpp"

namespace ffteleop::netem {

struct NetemChannelCounters {
  std::uint64_t sent = 0;        // samples given to send()
  std::uint64_t forwarded = 0;   // copies released by the link
  std::uint64_t delivered = 0;   // samples receive() returned
  std::uint64_t superseded = 0;  // released with a newer one in the same receive()
  std::uint64_t stale = 0;       // released, but not newer than the last delivered
};

template <typename Sample>
class NetemChannel final : public Channel<Sample> {
 public:
  // `sample_size_bytes` is what rate and slot count per sample;
  // `expected_in_flight` sizes the queue up front (it grows if needed).
  NetemChannel(ImpairmentEngine engine, std::size_t sample_size_bytes,
               std::size_t expected_in_flight = 1024)
      : engine_(std::move(engine)),
        sample_size_bytes_(sample_size_bytes),
        queue_(expected_in_flight) {}

  void send(std::int64_t now_ns, const Sample& sample) override {
    ++counters_.sent;
    const Decision decision = engine_.decide(now_ns, sample_size_bytes_, queue_.size());
    for (int i = 0; i < decision.copies; ++i) {
      queue_.push(decision.release_ns[static_cast<std::size_t>(i)], next_index_, sample);
    }
    ++next_index_;
  }

  std::optional<Sample> receive(std::int64_t now_ns) override {
    std::optional<QueuedCopy<Sample>> newest;
    queue_.release_due(now_ns, [&](QueuedCopy<Sample>&& copy) {
      ++counters_.forwarded;
      if (delivered_any_ && copy.index <= last_delivered_index_) {
        ++counters_.stale;
      } else if (!newest || copy.index > newest->index) {
        if (newest) ++counters_.superseded;
        newest = std::move(copy);
      } else {
        ++counters_.superseded;
      }
    });
    if (!newest) return std::nullopt;
    ++counters_.delivered;
    delivered_any_ = true;
    last_delivered_index_ = newest->index;
    return std::move(newest->sample);
  }

  // What a DDS KEEP_LAST 1 reader taken once per tick hands over (the live
  // slave's and master's readers): each released copy replaces the one
  // before it in the single history slot, so the copy released last is
  // handed over, whether or not it is newer than the one handed over before
  // (the receiving end's validator refuses an old one, docs/reliability.md).
  // The offline simulator's safety path reads through this; receive() keeps
  // the newest seq instead (the idealized reader).
  std::size_t receive_all(std::int64_t now_ns, std::span<Sample> out) override {
    std::optional<QueuedCopy<Sample>> last;
    queue_.release_due(now_ns, [&](QueuedCopy<Sample>&& copy) {
      ++counters_.forwarded;
      if (last) ++counters_.superseded;
      last = std::move(copy);
    });
    if (!last || out.empty()) return 0;
    ++counters_.delivered;
    if (!delivered_any_ || last->index > last_delivered_index_) {
      last_delivered_index_ = last->index;
      delivered_any_ = true;
    }
    out[0] = std::move(last->sample);
    return 1;
  }

  const NetemChannelCounters& counters() const { return counters_; }
  // Dropped, over-limit, duplicated and reordered samples are counted by the engine.
  const ImpairmentEngine& engine() const { return engine_; }
  std::size_t in_flight() const { return queue_.size(); }

 private:
  ImpairmentEngine engine_;
  std::size_t sample_size_bytes_;
  ReleaseQueue<Sample> queue_;
  std::uint64_t next_index_ = 0;
  bool delivered_any_ = false;
  std::uint64_t last_delivered_index_ = 0;
  NetemChannelCounters counters_;
};

}  // namespace ffteleop::netem
