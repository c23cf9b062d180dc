// Reads a recording (idl/recording.proto), complete record by complete record.
//
// A recording cut short by a crash, or damaged, is read up to its last good
// record: next() then returns nothing more and stop_reason(), stop_offset()
// and stop_detail() say why and where. No partial record is ever returned.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/edge/record/recording.hpp"

namespace ffteleop::record {
class Record;  // idl/recording.pb.h
}

namespace ffteleop {

class RecordingReader {
 public:
  // Opens `path` and reads its header. Throws std::runtime_error, naming the
  // path, for a missing or unreadable file, an empty one, one that is not a
  // recording (first record not an ffteleop header) and an unknown version.
  explicit RecordingReader(const std::string& path);
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  const RecordingHeader& header() const { return header_; }

  // The next record after the header, or nullopt once reading has stopped.
  // Records of a kind this build does not know (from a newer writer) are
  // skipped and counted.
  std::optional<RecordBody> next();

  ReadStop stop_reason() const { return stop_; }
  // One line: why reading stopped ("" while reading).
  const std::string& stop_detail() const { return stop_detail_; }
  // Byte offset where the first record not returned starts (for a clean end,
  // the file's size).
  std::uint64_t stop_offset() const { return offset_; }
  // Where the next record starts.
  std::uint64_t offset() const { return offset_; }
  // Complete records read, the header included (skipped ones too).
  std::uint64_t records_read() const { return records_read_; }
  std::uint64_t records_skipped() const { return records_skipped_; }

 private:
  // Reads and checks one framed record into `out` and moves past it; false
  // (with stop_ set, offset_ unchanged) when there is none.
  bool read_record(record::Record& out);
  void stop(ReadStop reason, std::string detail);
  // Makes at least `n` bytes available from offset_, unless the file ends
  // first; false then (or on a read error, with stop_ set to kIoError).
  bool ensure(std::size_t n);

  std::string path_;
  int fd_ = -1;
  RecordingHeader header_;
  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0;  // buffer_[begin_] is the byte at offset_
  std::size_t end_ = 0;
  bool at_eof_ = false;
  std::uint64_t offset_ = 0;
  std::uint64_t records_read_ = 0;
  std::uint64_t records_skipped_ = 0;
  ReadStop stop_ = ReadStop::kNone;
  std::string stop_detail_;
};

// The whole recording in memory (stop fields filled in as the reader left
// them). Throws what RecordingReader's constructor throws.
Recording read_recording(const std::string& path);

}  // namespace ffteleop
