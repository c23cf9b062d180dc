#include "view/batch_builder.hpp"

#include <algorithm>

namespace ffteleop::view {

namespace {

void append_varint(std::string& out, std::uint64_t value) {
  while (value >= 0x80) {
    out.push_back(static_cast<char>((value & 0x7f) | 0x80));
    value >>= 7;
  }
  out.push_back(static_cast<char>(value));
}

constexpr std::uint32_t kLengthDelimited = 2;
constexpr std::uint32_t kVarint = 0;
constexpr std::uint32_t kDroppedTotalField = 4;

}  // namespace

bool BatchBuilder::append(Field field, std::string_view message, std::int64_t stamp_ns) {
  // A tag and a length take at most 5 + 10 bytes.
  if (bytes_.size() + message.size() + 15 > max_bytes_) {
    ++dropped_total_;
    return false;
  }
  append_varint(bytes_, (static_cast<std::uint64_t>(field) << 3) | kLengthDelimited);
  append_varint(bytes_, message.size());
  bytes_.append(message);
  newest_stamp_ns_ = samples_ == 0 ? stamp_ns : std::max(newest_stamp_ns_, stamp_ns);
  ++samples_;
  return true;
}

bool BatchBuilder::take(std::string& out) {
  if (samples_ == 0) return false;
  if (dropped_total_ > 0) {
    append_varint(bytes_, (kDroppedTotalField << 3) | kVarint);
    append_varint(bytes_, dropped_total_);
  }
  out.swap(bytes_);
  bytes_.clear();
  samples_ = 0;
  return true;
}

}  // namespace ffteleop::view
