#include "common/edge/record/recording_writer.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <variant>

#include "common/edge/record/record_codec.hpp"

namespace ffteleop {

namespace {

// An event as it waits in the ring: its detail in a fixed array, so that
// pushing one never allocates.
struct PendingEvent {
  std::int64_t stamp_ns = 0;
  EventKind kind = EventKind::kInfo;
  double value = 0.0;
  std::uint8_t detail_size = 0;
  std::array<char, kEventDetailCapacity> detail;
};
static_assert(kEventDetailCapacity <= 255, "detail_size is one byte");

using Entry = std::variant<SentCommandEntry, ReceivedCommandEntry, SentStateEntry,
                           ReceivedStateEntry, SlaveStepEntry, PendingEvent>;
// A slot is filled by plain copies: no constructor that could allocate.
static_assert(std::is_trivially_copyable_v<Entry>);

// Bounded multi-producer single-consumer queue (Dmitry Vyukov's bounded MPMC
// queue with a single consumer). Each cell's sequence number says whose turn
// it is: pos (free for the producer that reserves pos), pos + 1 (filled, for
// the consumer), pos + capacity (free again, for the next lap).
class EntryRing {
 public:
  explicit EntryRing(std::size_t capacity)
      : mask_(std::bit_ceil(std::max<std::size_t>(capacity, 2)) - 1), cells_(new Cell[mask_ + 1]) {
    // Storing every cell's sequence also touches every page of the ring now,
    // so pushes never page-fault on fresh memory.
    for (std::size_t i = 0; i <= mask_; ++i) cells_[i].sequence.store(i, std::memory_order_relaxed);
  }

  template <typename Fill>
  bool try_push(Fill&& fill) noexcept {
    std::size_t pos = enqueue_.load(std::memory_order_relaxed);
    Cell* cell = nullptr;
    for (;;) {
      cell = &cells_[pos & mask_];
      const std::size_t seq = cell->sequence.load(std::memory_order_acquire);
      const auto diff = static_cast<std::intptr_t>(seq) - static_cast<std::intptr_t>(pos);
      if (diff == 0) {
        if (enqueue_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) break;
      } else if (diff < 0) {
        return false;  // the consumer has not freed this cell from the last lap: full
      } else {
        pos = enqueue_.load(std::memory_order_relaxed);  // another producer took pos
      }
    }
    fill(cell->value);
    cell->sequence.store(pos + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. False when empty, or when the next cell is reserved but
  // not yet filled (it is taken on the next call).
  bool try_pop(Entry& out) noexcept {
    const std::size_t pos = dequeue_.load(std::memory_order_relaxed);
    Cell& cell = cells_[pos & mask_];
    if (cell.sequence.load(std::memory_order_acquire) != pos + 1) return false;
    out = cell.value;
    cell.sequence.store(pos + mask_ + 1, std::memory_order_release);
    dequeue_.store(pos + 1, std::memory_order_release);
    return true;
  }

  std::size_t reserved() const noexcept { return enqueue_.load(std::memory_order_acquire); }
  std::size_t popped() const noexcept { return dequeue_.load(std::memory_order_acquire); }

 private:
  struct Cell {
    std::atomic<std::size_t> sequence{0};
    Entry value;
  };
  const std::size_t mask_;
  const std::unique_ptr<Cell[]> cells_;
  // Producers and the consumer each spin on their own cache line.
  alignas(64) std::atomic<std::size_t> enqueue_{0};
  alignas(64) std::atomic<std::size_t> dequeue_{0};
};

// Cuts `text` to at most `capacity` bytes without splitting a UTF-8 character.
std::size_t utf8_prefix_size(std::string_view text, std::size_t capacity) {
  if (text.size() <= capacity) return text.size();
  std::size_t n = capacity;
  while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xc0) == 0x80) --n;
  return n;
}

// Drain writes once this much is buffered, and at the end of each drain.
constexpr std::size_t kWriteChunkBytes = 256 * 1024;

// Where the last complete record among `bytes` (framed records, one after
// another: varint32 length, then that many bytes) ends, within their first
// `written` bytes.
std::size_t last_record_boundary(std::string_view bytes, std::size_t written) {
  std::size_t boundary = 0;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    std::uint64_t length = 0;
    std::size_t i = pos;
    for (int shift = 0; i < bytes.size() && shift < 35; shift += 7) {
      const auto byte = static_cast<unsigned char>(bytes[i++]);
      length |= std::uint64_t{byte & 0x7fu} << shift;
      if ((byte & 0x80u) == 0) break;
    }
    const std::uint64_t end = i + length;
    if (end > written) break;
    boundary = static_cast<std::size_t>(end);
    pos = boundary;
  }
  return boundary;
}

// The program's name for the line on stderr (e.g. "ffteleop-slave").
const char* program_name() {
  return program_invocation_short_name != nullptr && *program_invocation_short_name != '\0'
             ? program_invocation_short_name
             : "ffteleop";
}

// Why open(2) refused `path`, phrased for the person who chose it.
std::string open_error(const std::string& path, int err, bool overwrite) {
  struct stat st {};
  const bool is_link = ::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
  if (is_link && (err == EEXIST || err == ELOOP)) {
    return path +
           ": is a symbolic link; a recording is never written through one (choose another "
           "--record path)";
  }
  if (err == EEXIST && !overwrite) {
    return path +
           ": already exists; a recording is never overwritten unless asked (pass --overwrite, "
           "or set RecordingWriterOptions::overwrite), so remove it or choose another --record "
           "path";
  }
  return path + ": cannot create recording: " + std::strerror(err);
}

}  // namespace

class RecordingWriter::Impl {
 public:
  Impl(const std::string& path, const RecordingHeader& header, RecordingWriterOptions options)
      : path_(path), options_(options) {
    // O_NONBLOCK only so that opening a FIFO without a reader fails instead of
    // waiting; it is cleared at once.
    const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK |
                      (options_.overwrite ? O_TRUNC : O_EXCL);
    fd_ = ::open(path.c_str(), flags, 0644);
    if (fd_ < 0) throw std::runtime_error(open_error(path, errno, options_.overwrite));
    const int status_flags = ::fcntl(fd_, F_GETFL);
    if (status_flags >= 0) ::fcntl(fd_, F_SETFL, status_flags & ~O_NONBLOCK);
    const bool created = !options_.overwrite;
    record::Record r;
    record_codec::to_proto(header, *r.mutable_header());
    std::string bytes;
    record_codec::append_record(r, bytes);
    if (!write_all(bytes)) {
      const std::string reason(error());
      ::close(fd_);
      if (created) ::unlink(path.c_str());  // empty or cut: not a recording
      throw std::runtime_error(path + ": cannot write recording: " + reason);
    }
    started_ = true;
    if (!options_.synchronous) {
      try {
        ring_ = std::make_unique<EntryRing>(options_.ring_capacity);
        thread_ = std::thread([this] { run(); });
      } catch (...) {
        ::close(fd_);
        throw;
      }
    }
  }

  ~Impl() {
    try {
      close();
    } catch (const std::exception& e) {
      std::cerr << program_name() << ": " << e.what() << "\n";
    }
  }

  template <typename Fill>
  bool push(Fill&& fill) noexcept {
    if (closed_.load(std::memory_order_relaxed) || failed_.load(std::memory_order_relaxed)) {
      return false;
    }
    if (ring_) {
      if (ring_->try_push(fill)) return true;
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const std::lock_guard lock(mutex_);
    try {
      Entry entry;
      fill(entry);
      std::string bytes;
      encode(entry, bytes);
      return write_all(bytes);
    } catch (const std::exception& e) {
      record_failure(e.what(), 0);
      return false;
    }
  }

  void flush() {
    std::unique_lock lock(mutex_);
    if (ring_) {
      const std::size_t target = ring_->reserved();
      flush_requested_ = true;
      wake_.notify_one();
      drained_.wait(lock, [&] { return drained_through_ >= target || thread_done_; });
    }
    throw_if_failed();
  }

  void close() {
    if (closed_.exchange(true)) return;
    if (thread_.joinable()) {
      {
        const std::lock_guard lock(mutex_);
        stop_ = true;
      }
      wake_.notify_one();
      thread_.join();
    }
    const std::lock_guard lock(mutex_);
    const std::uint64_t drops = dropped_.load();
    std::string bytes;
    encode_event(realtime_now_ns(), EventKind::kStop, static_cast<double>(drops),
                 "recording closed, " + std::to_string(drops) + " entries dropped", bytes);
    write_all(bytes);
    // A FIFO or a character device cannot be synced (EINVAL): not a failure.
    if (::fdatasync(fd_) != 0 && errno != EINVAL && errno != EROFS) {
      record_failure("fdatasync", errno);
    }
    if (::close(fd_) != 0) record_failure("close", errno);
    fd_ = -1;
    throw_if_failed();
  }

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }
  std::string_view error() const noexcept {
    return failed() ? std::string_view(error_text_.data()) : std::string_view();
  }
  int error_number() const noexcept {
    return failed() ? error_number_.load(std::memory_order_relaxed) : 0;
  }
  const std::string& path() const noexcept { return path_; }

 private:
  // The writer thread: drain every period, or at once on flush() and close().
  void run() {
    // Never compete with the real-time loop that created us.
    sched_param param{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
    pthread_setname_np(pthread_self(), "ffteleop-rec");
    std::string buffer;
    buffer.reserve(2 * kWriteChunkBytes);
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait_for(lock, options_.drain_period, [&] { return stop_ || flush_requested_; });
      const bool stopping = stop_;
      flush_requested_ = false;
      drained_through_ = drain(buffer);
      drained_.notify_all();
      if (stopping) break;
    }
    thread_done_ = true;
    drained_.notify_all();
  }

  // Writes out everything in the ring; returns the ring position drained to.
  // Called with mutex_ held (for the file); the ring itself needs no lock.
  std::size_t drain(std::string& buffer) {
    Entry entry;
    while (ring_->try_pop(entry)) {
      if (failed_.load()) continue;  // nothing more is written: just free the ring
      encode(entry, buffer);
      if (buffer.size() >= kWriteChunkBytes) write_buffer(buffer);
    }
    const std::uint64_t drops = dropped_.load();
    if (drops > reported_drops_) {
      encode_event(realtime_now_ns(), EventKind::kWriterDropped,
                   static_cast<double>(drops - reported_drops_), "recording ring full", buffer);
      reported_drops_ = drops;
    }
    write_buffer(buffer);
    return ring_->popped();
  }

  void write_buffer(std::string& buffer) {
    if (!buffer.empty()) write_all(buffer);
    buffer.clear();
  }

  void encode(const Entry& entry, std::string& out) {
    std::visit(
        [&](const auto& e) {
          using T = std::decay_t<decltype(e)>;
          if constexpr (std::is_same_v<T, PendingEvent>) {
            encode_event(e.stamp_ns, e.kind, e.value,
                         std::string_view(e.detail.data(), e.detail_size), out);
          } else {
            record_codec::to_proto(RecordBody(e), scratch_);
            record_codec::append_record(scratch_, out);
          }
        },
        entry);
  }

  void encode_event(std::int64_t stamp_ns, EventKind kind, double value, std::string_view detail,
                    std::string& out) {
    scratch_.Clear();
    record_codec::to_proto(stamp_ns, kind, value, detail, *scratch_.mutable_event());
    record_codec::append_record(scratch_, out);
  }

  // After a failure nothing more is written: the file ends at its last good
  // record instead of having a hole in the middle.
  bool write_all(std::string_view bytes) {
    if (failed_.load()) return false;
    const std::string_view all = bytes;
    while (!bytes.empty()) {
      const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n <= 0) {
        if (n < 0 && errno == EINTR) continue;
        const int err = n < 0 ? errno : EIO;  // 0 bytes for a non-empty write: no progress
        write_failed(all, all.size() - bytes.size(), err);
        return false;
      }
      bytes.remove_prefix(static_cast<std::size_t>(n));
      file_size_ += static_cast<std::uint64_t>(n);
    }
    return true;
  }

  // A write of `all` failed with `err` after its first `done` bytes. Ends the
  // recording: cuts the record the write left incomplete (when the file can
  // be cut) and appends Event WRITER_FAILED, once, if the file takes it.
  void write_failed(std::string_view all, std::size_t done, int err) {
    record_failure("write", err);
    if (!started_) return;  // the header itself: the constructor throws
    const std::uint64_t partial = done - last_record_boundary(all, done);
    const std::uint64_t good_end = file_size_ - partial;
    if (partial > 0 && (::ftruncate(fd_, static_cast<off_t>(good_end)) != 0 ||
                        ::lseek(fd_, static_cast<off_t>(good_end), SEEK_SET) < 0)) {
      return;  // cannot cut (a pipe, a device): an event after it would be garbage
    }
    file_size_ = good_end;
    std::string bytes;
    encode_event(realtime_now_ns(), EventKind::kWriterFailed, err,
                 std::string("write: ") + std::strerror(err) + "; nothing after this is recorded",
                 bytes);
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n == static_cast<ssize_t>(bytes.size())) {
      file_size_ += bytes.size();
    } else if (n > 0 && ::ftruncate(fd_, static_cast<off_t>(good_end)) == 0) {
      ::lseek(fd_, static_cast<off_t>(good_end), SEEK_SET);  // no half event either
    }
  }

  // These two with mutex_ held (or before the thread starts). The first
  // failure is kept: its text is complete before failed_ turns true, so
  // error() may read it without a lock.
  void record_failure(const char* what, int err) {
    if (failed_.load()) return;
    if (err != 0) {
      std::snprintf(error_text_.data(), error_text_.size(), "%s: %s", what, std::strerror(err));
    } else {
      std::snprintf(error_text_.data(), error_text_.size(), "%s", what);
    }
    error_number_.store(err, std::memory_order_relaxed);
    failed_.store(true, std::memory_order_release);
    if (started_) {
      std::cerr << program_name() << ": " << path_
                << ": writing the recording failed: " << error_text_.data()
                << "; nothing more is recorded" << std::endl;
    }
  }
  void throw_if_failed() {
    if (failed_.load()) {
      throw std::runtime_error(path_ + ": writing the recording failed: " + error_text_.data());
    }
  }

  const std::string path_;
  const RecordingWriterOptions options_;
  int fd_ = -1;
  std::unique_ptr<EntryRing> ring_;  // none in synchronous mode
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<bool> closed_{false};
  std::atomic<bool> failed_{false};
  std::atomic<int> error_number_{0};
  std::array<char, 192> error_text_{};  // the first failure, set once before failed_
  bool started_ = false;                // the header is written
  std::uint64_t file_size_ = 0;         // bytes written to the file

  // Guards the file, the scratch message and the flags below. Producers never
  // take it in asynchronous mode.
  std::mutex mutex_;
  std::condition_variable wake_;     // writer thread: stop or flush requested
  std::condition_variable drained_;  // flush(): a drain finished
  bool stop_ = false;
  bool flush_requested_ = false;
  bool thread_done_ = false;
  std::size_t drained_through_ = 0;
  std::uint64_t reported_drops_ = 0;
  record::Record scratch_;
  std::thread thread_;
};

RecordingWriter::RecordingWriter(const std::string& path, const RecordingHeader& header,
                                 RecordingWriterOptions options)
    : impl_(std::make_unique<Impl>(path, header, options)) {}

RecordingWriter::~RecordingWriter() = default;

bool RecordingWriter::command_sent(const ForceCommand& command,
                                   std::int64_t send_stamp_ns) noexcept {
  return impl_->push([&](Entry& slot) { slot = SentCommandEntry{command, send_stamp_ns}; });
}

bool RecordingWriter::command_received(const ReceivedCommandEntry& entry) noexcept {
  return impl_->push([&](Entry& slot) { slot = entry; });
}

bool RecordingWriter::state_sent(const SlaveState& state) noexcept {
  return impl_->push([&](Entry& slot) { slot = SentStateEntry{state}; });
}

bool RecordingWriter::state_received(const ReceivedStateEntry& entry) noexcept {
  return impl_->push([&](Entry& slot) { slot = entry; });
}

bool RecordingWriter::slave_step(const SlaveStepEntry& entry) noexcept {
  return impl_->push([&](Entry& slot) { slot = entry; });
}

bool RecordingWriter::event(std::int64_t stamp_ns, EventKind kind, double value,
                            std::string_view detail) noexcept {
  const std::size_t size = utf8_prefix_size(detail, kEventDetailCapacity);
  return impl_->push([&](Entry& slot) {
    PendingEvent& e = slot.emplace<PendingEvent>();
    e.stamp_ns = stamp_ns;
    e.kind = kind;
    e.value = value;
    e.detail_size = static_cast<std::uint8_t>(size);
    if (size > 0) std::memcpy(e.detail.data(), detail.data(), size);  // data() may be null
  });
}

void RecordingWriter::flush() { impl_->flush(); }
void RecordingWriter::close() { impl_->close(); }
std::uint64_t RecordingWriter::dropped() const noexcept { return impl_->dropped(); }
bool RecordingWriter::failed() const noexcept { return impl_->failed(); }
std::string_view RecordingWriter::error() const noexcept { return impl_->error(); }
int RecordingWriter::error_number() const noexcept { return impl_->error_number(); }
const std::string& RecordingWriter::path() const noexcept { return impl_->path(); }

}  // namespace ffteleop
