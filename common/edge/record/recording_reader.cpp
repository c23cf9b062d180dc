#include "common/edge/record/recording_reader.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "common/edge/record/record_codec.hpp"

namespace ffteleop {

namespace {

constexpr std::size_t kReadChunkBytes = 64 * 1024;
// A 32-bit varint takes at most 5 bytes; any length we accept fits in 4.
constexpr std::size_t kMaxLengthPrefixBytes = 5;

std::string at_byte(std::uint64_t offset) { return "at byte " + std::to_string(offset); }

}  // namespace

RecordingReader::RecordingReader(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error(path + ": cannot open recording: " + std::strerror(errno));
  }
  record::Record first;
  std::string problem;
  if (!read_record(first)) {
    switch (stop_) {
      case ReadStop::kEndOfFile:
        problem = "empty file, not an ffteleop recording (not even its header was written)";
        break;
      case ReadStop::kTruncated:
        problem = "not an ffteleop recording, or its header is cut short: " + stop_detail_;
        break;
      case ReadStop::kIoError:
        problem = "cannot read recording: " + stop_detail_;
        break;
      default:
        problem = "not an ffteleop recording: " + stop_detail_;
        break;
    }
  } else if (!first.has_header()) {
    problem = "not an ffteleop recording: the first record is not a header";
  } else if (first.header().magic() != kRecordingMagic) {
    problem = "not an ffteleop recording: the header lacks the magic \"" +
              std::string(kRecordingMagic) + "\"";
  } else if (first.header().format_version() != kRecordingFormatVersion) {
    problem = "recording format version " + std::to_string(first.header().format_version()) +
              "; this ffteleop reads version " + std::to_string(kRecordingFormatVersion);
  }
  if (!problem.empty()) {
    ::close(fd_);
    throw std::runtime_error(path + ": " + problem);
  }
  header_ = record_codec::from_proto(first.header());
}

RecordingReader::~RecordingReader() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<RecordBody> RecordingReader::next() {
  record::Record r;
  while (stop_ == ReadStop::kNone) {
    const std::uint64_t start = offset_;
    if (!read_record(r)) break;
    if (r.has_header()) {
      // Undo the step over it: the stop offset names this record.
      offset_ = start;
      --records_read_;
      stop(ReadStop::kCorrupt, "a second header " + at_byte(start));
      break;
    }
    if (std::optional<RecordBody> body = record_codec::body_from_proto(r)) return body;
    ++records_skipped_;
  }
  return std::nullopt;
}

void RecordingReader::stop(ReadStop reason, std::string detail) {
  stop_ = reason;
  stop_detail_ = std::move(detail);
}

bool RecordingReader::ensure(std::size_t n) {
  while (end_ - begin_ < n) {
    if (at_eof_) return false;
    if (begin_ > 0) {  // keep the unread bytes at the front
      std::copy(buffer_.begin() + static_cast<std::ptrdiff_t>(begin_),
                buffer_.begin() + static_cast<std::ptrdiff_t>(end_), buffer_.begin());
      end_ -= begin_;
      begin_ = 0;
    }
    if (buffer_.size() < std::max(n, kReadChunkBytes)) buffer_.resize(std::max(n, kReadChunkBytes));
    const ssize_t got = ::read(fd_, buffer_.data() + end_, buffer_.size() - end_);
    if (got < 0) {
      if (errno == EINTR) continue;
      stop(ReadStop::kIoError,
           "read " + at_byte(offset_ + (end_ - begin_)) + ": " + std::strerror(errno));
      return false;
    }
    if (got == 0) at_eof_ = true;
    end_ += static_cast<std::size_t>(got);
  }
  return true;
}

bool RecordingReader::read_record(record::Record& out) {
  const std::string where = at_byte(offset_);
  std::uint64_t length = 0;
  std::size_t prefix = 0;
  for (;;) {
    if (prefix == kMaxLengthPrefixBytes) {
      stop(ReadStop::kCorrupt, "record " + where + ": bad length prefix (over 5 bytes)");
      return false;
    }
    if (!ensure(prefix + 1)) {
      if (stop_ != ReadStop::kNone) return false;  // read error
      if (prefix == 0) {
        stop(ReadStop::kEndOfFile, "end of file " + where);
      } else {
        stop(ReadStop::kTruncated, "record " + where + ": the file ends inside its length prefix");
      }
      return false;
    }
    const std::uint8_t byte = buffer_[begin_ + prefix];
    length |= std::uint64_t{byte & 0x7fu} << (7 * prefix);
    ++prefix;
    if ((byte & 0x80) == 0) break;
  }
  if (length == 0) {
    stop(ReadStop::kCorrupt, "record " + where + ": zero length");
    return false;
  }
  if (length > record_codec::kMaxRecordBytes) {
    stop(ReadStop::kCorrupt, "record " + where + ": declares " + std::to_string(length) +
                                 " bytes, over the 16 MiB limit");
    return false;
  }
  const auto size = static_cast<std::size_t>(length);
  if (!ensure(prefix + size)) {
    if (stop_ != ReadStop::kNone) return false;
    stop(ReadStop::kTruncated, "record " + where + ": declares " + std::to_string(size) +
                                   " bytes but the file ends after " +
                                   std::to_string(end_ - begin_ - prefix));
    return false;
  }
  const std::uint8_t* payload = buffer_.data() + begin_ + prefix;
  if (auto problem = record_codec::checksum_problem(payload, size)) {
    stop(ReadStop::kCorrupt,
         "record " + where + " (" + std::to_string(size) + " bytes): " + *problem);
    return false;
  }
  if (!out.ParseFromArray(payload, static_cast<int>(size))) {
    stop(ReadStop::kCorrupt,
         "record " + where + " (" + std::to_string(size) + " bytes): not a valid Record message");
    return false;
  }
  begin_ += prefix + size;
  offset_ += prefix + size;
  ++records_read_;
  return true;
}

Recording read_recording(const std::string& path) {
  RecordingReader reader(path);
  Recording recording;
  recording.path = path;
  recording.header = reader.header();
  while (std::optional<RecordBody> body = reader.next()) recording.add(std::move(*body));
  recording.stop = reader.stop_reason();
  recording.stop_detail = reader.stop_detail();
  recording.stop_offset = reader.stop_offset();
  recording.records_read = reader.records_read();
  // Older recordings stored backstepping's six signals in fixed fields and no names.
  if (recording.header.diagnostic_names.empty() && !recording.slave_steps.empty() &&
      recording.slave_steps.front().diagnostics.legacy) {
    recording.header.diagnostic_names.assign(kLegacyDiagnosticNames.begin(),
                                             kLegacyDiagnosticNames.end());
    recording.header.diagnostic_units.assign(kLegacyDiagnosticUnits.begin(),
                                             kLegacyDiagnosticUnits.end());
  }
  return recording;
}

}  // namespace ffteleop
