#include "common/edge/live/notice_queue.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "common/edge/rt/realtime.hpp"

namespace ffteleop::live {

namespace {

// write(2) all of it to stderr; a failing stderr is not worth more than that.
void write_stderr(const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(STDERR_FILENO, data, size);
    if (n <= 0) return;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

NoticeQueue::NoticeQueue(std::string program, std::size_t capacity,
                         std::chrono::milliseconds drain_period)
    : program_(std::move(program)),
      drain_period_(drain_period),
      mask_(std::bit_ceil(std::max<std::size_t>(capacity, 2)) - 1),
      cells_(new Cell[mask_ + 1]) {
  // Touches every cell now, so that a push never faults on a fresh page.
  for (std::size_t i = 0; i <= mask_; ++i) {
    cells_[i].sequence.store(i, std::memory_order_relaxed);
    cells_[i].text.fill('\0');
  }
  thread_ = std::thread([this] { run(); });
}

NoticeQueue::~NoticeQueue() { stop(); }

NoticeQueue::Cell* NoticeQueue::reserve() noexcept {
  std::size_t pos = enqueue_.load(std::memory_order_relaxed);
  for (;;) {
    Cell* cell = &cells_[pos & mask_];
    const std::size_t seq = cell->sequence.load(std::memory_order_acquire);
    const auto diff = static_cast<std::intptr_t>(seq) - static_cast<std::intptr_t>(pos);
    if (diff == 0) {
      if (enqueue_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) return cell;
    } else if (diff < 0) {
      return nullptr;  // full
    } else {
      pos = enqueue_.load(std::memory_order_relaxed);
    }
  }
}

void NoticeQueue::publish(Cell* cell) noexcept {
  const std::size_t pos = cell->sequence.load(std::memory_order_relaxed);
  cell->sequence.store(pos + 1, std::memory_order_release);
}

void NoticeQueue::write_now(std::string_view line) const noexcept {
  char buffer[kLineCapacity + 128];
  const int head = std::snprintf(buffer, sizeof buffer, "%s: ", program_.c_str());
  std::size_t size = head > 0 ? std::min(static_cast<std::size_t>(head), sizeof buffer - 1) : 0;
  const std::size_t body = std::min(line.size(), sizeof buffer - 1 - size);
  if (body > 0) std::memcpy(buffer + size, line.data(), body);
  size += body;
  buffer[size++] = '\n';
  write_stderr(buffer, size);
}

bool NoticeQueue::push(std::string_view line) noexcept {
  if (stopped_.load(std::memory_order_acquire)) {
    write_now(line);  // no loop any more: nothing to protect
    return true;
  }
  Cell* cell = reserve();
  if (cell == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::size_t n = std::min(line.size(), kLineCapacity);
  if (n > 0) std::memcpy(cell->text.data(), line.data(), n);
  if (line.size() > kLineCapacity) std::memcpy(cell->text.data() + n - 3, "...", 3);
  cell->size = static_cast<std::uint16_t>(n);
  publish(cell);
  return true;
}

bool NoticeQueue::pushf(const char* format, ...) noexcept {
  if (stopped_.load(std::memory_order_acquire)) {
    char text[kLineCapacity];
    va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(text, sizeof text, format, args);
    va_end(args);
    write_now(std::string_view(text, n > 0 ? std::min<std::size_t>(n, sizeof text - 1) : 0));
    return true;
  }
  Cell* cell = reserve();
  if (cell == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(cell->text.data(), kLineCapacity, format, args);
  va_end(args);
  std::size_t size = 0;
  if (n > 0) {
    size = std::min(static_cast<std::size_t>(n), kLineCapacity - 1);
    if (static_cast<std::size_t>(n) >= kLineCapacity) {
      std::memcpy(cell->text.data() + size - 3, "...", 3);
    }
  }
  cell->size = static_cast<std::uint16_t>(size);
  publish(cell);
  return true;
}

std::size_t NoticeQueue::drain() {
  std::size_t written = 0;
  char line[kLineCapacity];
  for (;;) {
    const std::size_t pos = dequeue_.load(std::memory_order_relaxed);
    Cell& cell = cells_[pos & mask_];
    if (cell.sequence.load(std::memory_order_acquire) != pos + 1) break;
    std::memcpy(line, cell.text.data(), cell.size);
    const std::size_t size = cell.size;
    cell.sequence.store(pos + mask_ + 1, std::memory_order_release);
    dequeue_.store(pos + 1, std::memory_order_release);
    write_now(std::string_view(line, size));
    ++written;
  }
  return written;
}

void NoticeQueue::run() {
  // Started by a thread that may already be real-time (the relay's reload
  // worker is, for instance): never compete with the loop.
  rt::reset_thread_to_normal();
  pthread_setname_np(pthread_self(), "ffteleop-notice");
  while (!stopping_.load(std::memory_order_acquire)) {
    drain();
    std::this_thread::sleep_for(drain_period_);
  }
  drain();
}

void NoticeQueue::flush() {
  const std::size_t target = enqueue_.load(std::memory_order_acquire);
  while (dequeue_.load(std::memory_order_acquire) < target && thread_.joinable() &&
         !stopped_.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void NoticeQueue::stop() {
  if (stopped_.exchange(true)) return;
  stopping_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  drain();  // a line that was reserved while stopping
  const std::uint64_t drops = dropped();
  if (drops > 0) {
    char line[160];
    const int n =
        std::snprintf(line, sizeof line, "%s: %llu notices dropped (the notice queue was full)\n",
                      program_.c_str(), static_cast<unsigned long long>(drops));
    if (n > 0) write_stderr(line, std::min(static_cast<std::size_t>(n), sizeof line - 1));
  }
}

}  // namespace ffteleop::live
