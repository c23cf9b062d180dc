// A one-way link between master and slave in virtual time. The simulator sends
// each sample when it is produced and asks for the newest delivered one (by
// seq, as a DDS reader acting on KEEP_LAST 1 would). The constant-delay channel
// is below; the netem impairment engine implements the same interface.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace ffteleop {

template <typename Sample>
class Channel {
 public:
  virtual ~Channel() = default;
  virtual void send(std::int64_t now_ns, const Sample& sample) = 0;
  // The newest sample delivered at or before now, if any arrived since the last call.
  virtual std::optional<Sample> receive(std::int64_t now_ns) = 0;
  // Every sample the receiving end's reader hands over at now, in arrival
  // order, into `out` (at most out.size()); returns how many. By default the
  // one receive() returns; a channel that models a reader which also hands
  // over late (reordered) copies, as DDS does, overrides it.
  virtual std::size_t receive_all(std::int64_t now_ns, std::span<Sample> out) {
    if (out.empty()) return 0;
    std::optional<Sample> newest = receive(now_ns);
    if (!newest) return 0;
    out[0] = *newest;
    return 1;
  }
};

// Delivers every sample exactly `delay_ns` after it was sent, in order. A ring
// buffer sized for the samples in flight, so sending never allocates.
template <typename Sample>
class ConstantDelayChannel final : public Channel<Sample> {
 public:
  ConstantDelayChannel(std::int64_t delay_ns, std::int64_t send_period_ns)
      : delay_ns_(delay_ns),
        slots_(static_cast<std::size_t>(delay_ns / std::max<std::int64_t>(send_period_ns, 1)) + 4) {
  }

  void send(std::int64_t now_ns, const Sample& sample) override {
    if (count_ == slots_.size()) grow();
    slots_[(head_ + count_) % slots_.size()] = {now_ns + delay_ns_, sample};
    ++count_;
  }

  std::optional<Sample> receive(std::int64_t now_ns) override {
    std::optional<Sample> newest;
    while (count_ > 0 && slots_[head_].release_ns <= now_ns) {
      newest = slots_[head_].sample;
      head_ = (head_ + 1) % slots_.size();
      --count_;
    }
    return newest;
  }

 private:
  struct Slot {
    std::int64_t release_ns = 0;
    Sample sample{};
  };

  // Only if the sender outpaces the period it declared.
  void grow() {
    std::vector<Slot> bigger(slots_.size() * 2);
    for (std::size_t i = 0; i < count_; ++i) bigger[i] = slots_[(head_ + i) % slots_.size()];
    slots_.swap(bigger);
    head_ = 0;
  }

  std::int64_t delay_ns_;
  std::vector<Slot> slots_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

}  // namespace ffteleop
