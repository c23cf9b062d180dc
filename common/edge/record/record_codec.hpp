// Internal to common/edge/record: plain structs <-> idl/recording.proto messages,
// and the byte framing of one record (varint length, message, CRC-32C).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/edge/record/recording.hpp"
#include "idl/recording.pb.h"

namespace ffteleop::record_codec {

// A record longer than this is taken for corruption, not allocated: real ones
// are a few hundred bytes (a header with its scenario, a few kilobytes).
inline constexpr std::uint32_t kMaxRecordBytes = 16u << 20;

// The trailer every record ends with: tag of `fixed32 crc32c = 15` and 4 bytes.
inline constexpr std::uint8_t kCrcTag = (15 << 3) | 5;
inline constexpr std::size_t kCrcTrailerBytes = 5;

// CRC-32C (Castagnoli), as in iSCSI and ext4; crc32c("123456789") = 0xe3069283.
std::uint32_t crc32c(const void* data, std::size_t size);

// Appends `record` (whose crc32c field must be unset) as one framed record.
void append_record(const record::Record& record, std::string& out);

// Why the `size` bytes of a framed record's payload fail their checksum, or
// nullopt if they pass.
std::optional<std::string> checksum_problem(const std::uint8_t* payload, std::size_t size);

// Proto3 strings must be valid UTF-8 or the parser rejects the whole record;
// replaces each invalid byte with U+FFFD.
std::string valid_utf8(std::string_view text);

void to_proto(const RecordingHeader& header, record::Header& out);
void to_proto(const SentCommandEntry& entry, record::CommandSent& out);
void to_proto(const ReceivedCommandEntry& entry, record::CommandReceived& out);
void to_proto(const SentStateEntry& entry, record::StateSent& out);
void to_proto(const ReceivedStateEntry& entry, record::StateReceived& out);
void to_proto(const SlaveStepEntry& entry, record::SlaveStep& out);
void to_proto(std::int64_t stamp_ns, EventKind kind, double value, std::string_view detail,
              record::Event& out);
void to_proto(const EventEntry& entry, record::Event& out);
// Fills the oneof of `out` (cleared first).
void to_proto(const RecordBody& body, record::Record& out);

RecordingHeader from_proto(const record::Header& header);
// nullopt for a record of a kind this build does not know (or a header).
std::optional<RecordBody> body_from_proto(const record::Record& record);

}  // namespace ffteleop::record_codec
