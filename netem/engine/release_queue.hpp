// Copies waiting for their release instant, earliest first (ties in send
// order): the one queue both the offline NetemChannel and the live relay
// (netem/relay) hold their delayed samples in, so they release alike.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace ffteleop::netem {

// What next_release_ns() returns when nothing waits.
inline constexpr std::int64_t kNoRelease = std::numeric_limits<std::int64_t>::max();

template <typename Sample>
struct QueuedCopy {
  std::int64_t release_ns = 0;
  std::uint64_t index = 0;  // send order of the sample it copies
  Sample sample{};
};

template <typename Sample>
class ReleaseQueue {
 public:
  // Sized up front for `expected_in_flight` copies; it grows if needed.
  explicit ReleaseQueue(std::size_t expected_in_flight = 1024) {
    heap_.reserve(expected_in_flight);
  }

  void push(std::int64_t release_ns, std::uint64_t index, const Sample& sample) {
    heap_.push_back(QueuedCopy<Sample>{release_ns, index, sample});
    std::push_heap(heap_.begin(), heap_.end(), LeavesLater{});
  }

  // The earliest release instant, kNoRelease when empty.
  std::int64_t next_release_ns() const {
    return heap_.empty() ? kNoRelease : heap_.front().release_ns;
  }

  // Calls `release(QueuedCopy&&)` for every copy due at `now_ns`, in release
  // order; returns how many.
  template <typename Fn>
  std::size_t release_due(std::int64_t now_ns, Fn&& release) {
    std::size_t n = 0;
    while (!heap_.empty() && heap_.front().release_ns <= now_ns) {
      std::pop_heap(heap_.begin(), heap_.end(), LeavesLater{});
      QueuedCopy<Sample> copy = std::move(heap_.back());
      heap_.pop_back();
      release(std::move(copy));
      ++n;
    }
    return n;
  }

  std::size_t size() const { return heap_.size(); }
  bool empty() const { return heap_.empty(); }

 private:
  struct LeavesLater {
    bool operator()(const QueuedCopy<Sample>& a, const QueuedCopy<Sample>& b) const {
      return a.release_ns != b.release_ns ? a.release_ns > b.release_ns : a.index > b.index;
    }
  };
  std::vector<QueuedCopy<Sample>> heap_;
};

}  // namespace ffteleop::netem
