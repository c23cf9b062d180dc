// The /batch channel's message, built by appending samples already
// serialized for their own channels (docs/view.md "Channels"): a repeated
// message field on the wire is the field's tag, the length and the bytes, so
// a batch costs a copy, not a second serialization. Pure: no locks, no
// clocks; the caller serializes access and decides when to take().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace ffteleop::view {

class BatchBuilder {
 public:
  // idl/view.proto Batch's repeated fields.
  enum Field : std::uint32_t { kSlaveStates = 1, kMasterCommands = 2, kLink = 3 };

  explicit BatchBuilder(std::size_t max_bytes = 1u << 20) : max_bytes_(max_bytes) {}

  // Appends one serialized message to `field`, with its stamp (the batch's
  // time is the newest). False, and counted, when the batch would pass its
  // size bound.
  bool append(Field field, std::string_view message, std::int64_t stamp_ns);

  bool empty() const { return samples_ == 0; }
  std::size_t samples() const { return samples_; }
  std::int64_t newest_stamp_ns() const { return newest_stamp_ns_; }
  std::uint64_t dropped_total() const { return dropped_total_; }

  // Moves the batch (with its dropped_total field) into `out` and starts a
  // new one. False, and `out` untouched, when it is empty.
  bool take(std::string& out);

 private:
  std::size_t max_bytes_;
  std::string bytes_;
  std::size_t samples_ = 0;
  std::int64_t newest_stamp_ns_ = 0;
  std::uint64_t dropped_total_ = 0;
};

}  // namespace ffteleop::view
