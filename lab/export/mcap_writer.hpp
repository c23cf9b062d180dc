// A streaming MCAP writer (docs/view.md "Export"): the MCAP container format,
// major version 0, written chunk by chunk so a file of any length needs only
// one chunk in memory.
//
// Layout written: magic, Header, the Schema and Channel records (in the data
// section, before or inside the chunk that first uses them), Metadata records,
// Chunks (compression "" i.e. none, uncompressed CRC-32 filled in) each followed
// by its MessageIndex records (one per channel with messages in the chunk),
// DataEnd (CRC-32 of the data section), the summary section (Schemas, Channels,
// Statistics, ChunkIndexes, MetadataIndexes), one SummaryOffset per summary
// group, the Footer (summary CRC-32) and the closing magic. Nothing depends on
// the wall clock: the same calls write the same bytes.
//
// The file is written as PATH.tmp and renamed to PATH by close(); a writer
// destroyed before close() (an error, an exception) removes PATH.tmp, so PATH
// is either complete or untouched.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ffteleop::mcap {

// CRC-32 (ISO-HDLC, the zlib/PNG one) as MCAP uses it; crc32("123456789") = 0xcbf43926.
// Continue a running CRC by passing the previous result as `crc`.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

// MCAP's record opcodes.
enum class Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0b,
  kMetadata = 0x0c,
  kMetadataIndex = 0x0d,
  kSummaryOffset = 0x0e,
  kDataEnd = 0x0f,
};

// The 8 bytes an MCAP file starts and ends with.
inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

using StringMap = std::vector<std::pair<std::string, std::string>>;  // written sorted by key

struct WriterOptions {
  std::string profile;  // Header.profile ("" for none)
  std::string library;  // Header.library, e.g. "ffteleop 0.8.0"
  // A chunk is closed once its records reach this many bytes.
  std::size_t chunk_size = 1u << 20;
};

class Writer {
 public:
  // Creates PATH.tmp (truncating a stale one) and writes the magic and Header.
  // Throws std::runtime_error naming the file and errno's reason.
  Writer(std::string path, WriterOptions options);
  ~Writer();  // without close(): removes PATH.tmp
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Ids from 1 (0 means "no schema" to MCAP).
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  // Ids from 0. `schema_id` 0: messages without a schema.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, StringMap metadata = {});
  // A Metadata record (closes the open chunk: metadata lives outside chunks).
  void add_metadata(std::string_view name, StringMap entries);

  // One Message record; its sequence is the channel's own counter (0, 1, ...).
  void write_message(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                     std::string_view data);

  // Writes the rest of the file, flushes it to disk and renames PATH.tmp to PATH.
  void close();

  std::uint64_t message_count(std::uint16_t channel_id) const;
  std::uint64_t bytes_written() const { return offset_; }
  const std::string& path() const { return path_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time = 0;
    std::uint64_t end_time = 0;
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length = 0;
    std::uint64_t size = 0;  // uncompressed = compressed
  };
  struct MetadataIndexEntry {
    std::uint64_t offset = 0;
    std::uint64_t length = 0;
    std::string name;
  };

  void write_file(std::string_view bytes);  // to the file, offset_ and the running CRC
  void flush_chunk();
  [[noreturn]] void fail(const char* what, int error);

  std::string path_;
  std::string tmp_path_;
  WriterOptions options_;
  int fd_ = -1;
  bool closed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;  // of every byte so far (until DataEnd)

  std::vector<std::string> schema_records_;   // content of each Schema record, by id - 1
  std::vector<std::string> channel_records_;  // content of each Channel record, by id
  std::vector<std::uint64_t> channel_counts_;

  // The open chunk.
  std::string chunk_;
  std::uint64_t chunk_start_ = 0;
  std::uint64_t chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;

  std::vector<ChunkIndexEntry> chunks_;
  std::vector<MetadataIndexEntry> metadata_;
  std::uint64_t message_count_ = 0;
  std::uint64_t start_time_ = 0;
  std::uint64_t end_time_ = 0;
};

}  // namespace ffteleop::mcap
