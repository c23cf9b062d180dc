// One-line notices on stderr from a real-time loop, without the loop ever
// writing to stderr itself (docs/realtime.md). The loop copies a line into a
// slot of a ring preallocated at construction and returns: no allocation, no
// lock, no system call, never blocks. When the ring is full the line is
// dropped and counted. A thread of its own (SCHED_OTHER, started by the
// constructor, so before the loop thread turns real-time) drains the ring
// every `drain_period` and writes each line as "<program>: <line>\n".
// stop() (or the destructor) drains what is left and, if lines were dropped,
// says how many.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

namespace ffteleop::live {

class NoticeQueue {
 public:
  // Bytes of a line that are kept; a longer one is cut (and ends in "...").
  static constexpr std::size_t kLineCapacity = 512;

  explicit NoticeQueue(std::string program, std::size_t capacity = 64,
                       std::chrono::milliseconds drain_period = std::chrono::milliseconds(10));
  ~NoticeQueue();
  NoticeQueue(const NoticeQueue&) = delete;
  NoticeQueue& operator=(const NoticeQueue&) = delete;

  // Real-time safe. False if the line was dropped (ring full). After stop()
  // the line is written at once instead (no loop is left to protect).
  bool push(std::string_view line) noexcept;
  // printf-style into the slot (vsnprintf: no allocation for the formats
  // used here: %s %d %lld %f and friends).
  bool pushf(const char* format, ...) noexcept __attribute__((format(printf, 2, 3)));

  // Blocks until every line pushed before the call is written. Not for the loop.
  void flush();
  // Drains, stops the thread, reports drops. A second call does nothing.
  void stop();

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  const std::string& program() const noexcept { return program_; }

 private:
  struct Cell {
    std::atomic<std::size_t> sequence{0};
    std::uint16_t size = 0;
    std::array<char, kLineCapacity> text;
  };
  Cell* reserve() noexcept;  // a free cell, or null when full
  void publish(Cell* cell) noexcept;
  void write_now(std::string_view line) const noexcept;
  std::size_t drain();  // consumer: writes what is there; returns lines written
  void run();

  const std::string program_;
  const std::chrono::milliseconds drain_period_;
  const std::size_t mask_;
  const std::unique_ptr<Cell[]> cells_;
  alignas(64) std::atomic<std::size_t> enqueue_{0};
  alignas(64) std::atomic<std::size_t> dequeue_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<bool> stopping_{false};
  std::atomic<bool> stopped_{false};
  std::thread thread_;
};

}  // namespace ffteleop::live
