// Writes a recording (idl/recording.proto) from the live 1 kHz loops.
//
// The record methods are real-time safe: each copies its arguments into one
// slot of a ring preallocated at construction and returns; it never blocks,
// never allocates and never makes a system call. When the ring is full the
// entry is dropped and counted (the method returns false). A background
// thread drains the ring every `drain_period`, serializes the entries and
// write(2)s them, so every record is in the kernel, visible to readers and
// safe from a kill -9 of the process, within about 20 ms of being pushed (the
// promise is 100 ms). Not fsync'd before close(): a power cut may lose the
// last seconds, a crash of the process loses nothing.
//
// Several threads may push at once (the control loop and, say, DDS listener
// threads reporting events): the ring is a bounded multi-producer,
// single-consumer queue (D. Vyukov's), lock-free for the producers. Records
// appear in the file in the order their pushes reserved ring slots.
//
// The writer owns the end of the file: close() (or the destructor) drains the
// ring and appends Event STOP whose value is dropped(), so a recording that
// does not end with STOP was not closed (its process died). Callers do not
// push STOP themselves. Drops are also recorded as they happen: the writer
// thread appends Event WRITER_DROPPED (value: entries dropped since the last
// such event) when it sees the drop count grow, so a crash keeps them too.
//
// A write that fails (a full disk, an I/O error) ends the recording: nothing
// more is written, so the file ends at its last complete record instead of
// having a hole in the middle. The writer then cuts off any part of a record
// the failed write left behind and, if the file still takes it, appends
// Event WRITER_FAILED (value: errno; detail: the reason) as its last record.
// It prints one line on stderr naming the file and the reason, failed() turns
// true (lock-free, for the loop to poll), every later push returns false, and
// flush() and close() throw, so that the program can exit with a non-zero
// status.
//
// The file is created, never overwritten, unless RecordingWriterOptions::
// overwrite says so: an existing file at the path is refused with an error
// that names it. Symbolic links are never followed (O_NOFOLLOW), with or
// without overwrite.
//
// Construct the writer before raising the loop thread's priority or pinning
// it: the writer's own thread resets itself to SCHED_OTHER but inherits the
// creator's CPU affinity.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "common/edge/record/recording.hpp"

namespace ffteleop {

struct RecordingWriterOptions {
  // Entries the ring holds, rounded up to a power of two. A 1 kHz loop pushes
  // about three per period: 16384 is five seconds of a stalled disk.
  std::size_t ring_capacity = 16384;
  // How often the writer thread wakes to drain the ring.
  std::chrono::milliseconds drain_period{10};
  // Encode and write each entry in the calling thread at once, with no ring
  // and no thread: for tests and offline tools. Not real-time safe.
  bool synchronous = false;
  // Replace (truncate) a file that already exists at the path. Off: an
  // existing file, or a symbolic link, is refused and left as it is.
  bool overwrite = false;
};

// Bytes of an event's detail that are kept (cut at a UTF-8 character boundary).
inline constexpr std::size_t kEventDetailCapacity = 128;

class RecordingWriter {
 public:
  // Creates the file (O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC; with
  // options.overwrite, O_TRUNC instead of O_EXCL) and writes the header at
  // once; throws std::runtime_error naming the path and the reason. A file
  // this call created and could not write the header to is removed.
  RecordingWriter(const std::string& path, const RecordingHeader& header,
                  RecordingWriterOptions options = {});
  // Closes, if not yet closed; reports a failure on stderr, as it cannot throw.
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Each returns false if the entry was not recorded: the ring was full (the
  // entry is counted in dropped()), the writer is closed, or writing has
  // failed (failed()).
  bool command_sent(const ForceCommand& command, std::int64_t send_stamp_ns) noexcept;
  bool command_received(const ReceivedCommandEntry& entry) noexcept;
  bool state_sent(const SlaveState& state) noexcept;
  bool state_received(const ReceivedStateEntry& entry) noexcept;
  bool slave_step(const SlaveStepEntry& entry) noexcept;
  // `detail` is copied, up to kEventDetailCapacity bytes.
  bool event(std::int64_t stamp_ns, EventKind kind, double value = 0.0,
             std::string_view detail = {}) noexcept;

  // Blocks until everything pushed before the call is in the kernel; throws
  // std::runtime_error if writing has failed. Not for the real-time thread.
  void flush();
  // Drains, appends Event STOP (value: dropped()), fdatasync()s and closes.
  // Throws std::runtime_error if any write failed. Pushes racing close() may
  // be lost: stop the producers first. A second call does nothing.
  void close();

  std::uint64_t dropped() const noexcept;  // entries refused because the ring was full
  // True once a write has failed; nothing is recorded after that. Lock-free
  // and real-time safe: a loop may poll it every period.
  bool failed() const noexcept;
  // The first failure, e.g. "write: No space left on device"; empty while
  // failed() is false. Lock-free; the text never changes once set.
  std::string_view error() const noexcept;
  // errno of the first failure (0 while none, or for a failure without one).
  int error_number() const noexcept;
  const std::string& path() const noexcept;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffteleop
