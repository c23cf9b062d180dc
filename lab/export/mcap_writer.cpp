#include "lab/export/mcap_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ffteleop::mcap {

namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

// Little-endian primitives of MCAP's records.
void put_u8(std::string& out, std::uint8_t v) { out.push_back(static_cast<char>(v)); }
void put_u16(std::string& out, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_string(std::string& out, std::string_view s) {
  if (s.size() > 0xffffffffu) throw std::length_error("mcap: string longer than 4 GiB");
  put_u32(out, static_cast<std::uint32_t>(s.size()));
  out.append(s);
}
// Map<string, string>: byte length, then key/value pairs, sorted by key.
void put_string_map(std::string& out, StringMap map) {
  std::stable_sort(map.begin(), map.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string body;
  for (const auto& [k, v] : map) {
    put_string(body, k);
    put_string(body, v);
  }
  put_string(out, body);
}
// One record: opcode, content length, content.
void put_record(std::string& out, Op op, std::string_view content) {
  put_u8(out, static_cast<std::uint8_t>(op));
  put_u64(out, content.size());
  out.append(content);
}
std::string record(Op op, std::string_view content) {
  std::string out;
  out.reserve(9 + content.size());
  put_record(out, op, content);
  return out;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = kCrcTable[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

Writer::Writer(std::string path, WriterOptions options)
    : path_(std::move(path)), tmp_path_(path_ + ".tmp"), options_(std::move(options)) {
  if (options_.chunk_size == 0) options_.chunk_size = 1;
  fd_ = ::open(tmp_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("cannot create", errno);
  std::string head(kMagic);
  std::string header;
  put_string(header, options_.profile);
  put_string(header, options_.library);
  put_record(head, Op::kHeader, header);
  try {
    write_file(head);
  } catch (...) {  // the destructor does not run for a constructor that throws
    ::close(fd_);
    ::unlink(tmp_path_.c_str());
    throw;
  }
  chunk_.reserve(options_.chunk_size + 4096);
}

Writer::~Writer() {
  if (fd_ >= 0) ::close(fd_);
  if (!closed_) ::unlink(tmp_path_.c_str());
}

void Writer::fail(const char* what, int error) {
  throw std::runtime_error(tmp_path_ + ": " + what + ": " + std::strerror(error));
}

void Writer::write_file(std::string_view bytes) {
  data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  offset_ += bytes.size();
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::string_view data) {
  if (closed_) throw std::logic_error("mcap: add_schema after close");
  if (schema_records_.size() >= 0xfffe) throw std::length_error("mcap: too many schemas");
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string content;
  put_u16(content, id);
  put_string(content, name);
  put_string(content, encoding);
  put_string(content, data);  // uint32 length-prefixed bytes
  const std::string bytes = record(Op::kSchema, content);
  // Outside a chunk unless messages are already buffered (a reader must meet a
  // schema before the messages of its channels).
  if (chunk_.empty()) {
    write_file(bytes);
  } else {
    chunk_ += bytes;
  }
  schema_records_.push_back(std::move(content));
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding, StringMap metadata) {
  if (closed_) throw std::logic_error("mcap: add_channel after close");
  if (schema_id > schema_records_.size()) throw std::invalid_argument("mcap: unknown schema id");
  if (channel_records_.size() >= 0xffff) throw std::length_error("mcap: too many channels");
  const auto id = static_cast<std::uint16_t>(channel_records_.size());
  std::string content;
  put_u16(content, id);
  put_u16(content, schema_id);
  put_string(content, topic);
  put_string(content, message_encoding);
  put_string_map(content, std::move(metadata));
  const std::string bytes = record(Op::kChannel, content);
  if (chunk_.empty()) {
    write_file(bytes);
  } else {
    chunk_ += bytes;
  }
  channel_records_.push_back(std::move(content));
  channel_counts_.push_back(0);
  return id;
}

void Writer::add_metadata(std::string_view name, StringMap entries) {
  if (closed_) throw std::logic_error("mcap: add_metadata after close");
  flush_chunk();
  std::string content;
  put_string(content, name);
  put_string_map(content, std::move(entries));
  const std::string bytes = record(Op::kMetadata, content);
  metadata_.push_back({offset_, bytes.size(), std::string(name)});
  write_file(bytes);
}

void Writer::write_message(std::uint16_t channel_id, std::uint64_t log_time,
                           std::uint64_t publish_time, std::string_view data) {
  if (closed_) throw std::logic_error("mcap: write_message after close");
  if (channel_id >= channel_records_.size()) {
    throw std::invalid_argument("mcap: unknown channel id");
  }
  std::uint64_t& count = channel_counts_[channel_id];
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  put_u8(chunk_, static_cast<std::uint8_t>(Op::kMessage));
  put_u64(chunk_, 2 + 4 + 8 + 8 + data.size());
  put_u16(chunk_, channel_id);
  put_u32(chunk_, static_cast<std::uint32_t>(count));  // wraps after 2^32, as MCAP's field does
  put_u64(chunk_, log_time);
  put_u64(chunk_, publish_time);
  chunk_.append(data);
  ++count;
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time;
    chunk_has_messages_ = true;
  } else {
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
  }
  if (message_count_ == 0) {
    start_time_ = end_time_ = log_time;
  } else {
    start_time_ = std::min(start_time_, log_time);
    end_time_ = std::max(end_time_, log_time);
  }
  ++message_count_;
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  if (!chunk_has_messages_) {  // only schema/channel records: they stand alone
    write_file(chunk_);
    chunk_.clear();
    return;
  }
  ChunkIndexEntry entry;
  entry.start_time = chunk_start_;
  entry.end_time = chunk_end_;
  entry.offset = offset_;
  entry.size = chunk_.size();
  std::string head;
  put_u8(head, static_cast<std::uint8_t>(Op::kChunk));
  const std::uint64_t content_length = 8 + 8 + 8 + 4 + 4 /* "" */ + 8 + chunk_.size();
  put_u64(head, content_length);
  put_u64(head, chunk_start_);
  put_u64(head, chunk_end_);
  put_u64(head, chunk_.size());                        // uncompressed_size
  put_u32(head, crc32(chunk_.data(), chunk_.size()));  // uncompressed_crc
  put_string(head, "");                                // compression: none
  put_u64(head, chunk_.size());                        // records: uint64 length-prefixed
  write_file(head);
  write_file(chunk_);
  entry.length = head.size() + chunk_.size();

  const std::uint64_t index_start = offset_;
  std::string indexes;
  for (const auto& [channel, entries] : chunk_index_) {
    entry.message_index_offsets[channel] = index_start + indexes.size();
    std::string content;
    put_u16(content, channel);
    put_u32(content, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) {
      put_u64(content, time);
      put_u64(content, offset);
    }
    put_record(indexes, Op::kMessageIndex, content);
  }
  write_file(indexes);
  entry.message_index_length = indexes.size();
  chunks_.push_back(std::move(entry));

  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

std::uint64_t Writer::message_count(std::uint16_t channel_id) const {
  return channel_id < channel_counts_.size() ? channel_counts_[channel_id] : 0;
}

void Writer::close() {
  if (closed_) return;
  flush_chunk();
  {
    std::string content;
    put_u32(content, data_crc_);  // of every byte from the magic up to here
    write_file(record(Op::kDataEnd, content));
  }

  // The summary section, one group per record kind, each noted for the offsets.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    Op op;
    std::uint64_t start;
    std::uint64_t length;
  };
  std::vector<Group> groups;
  const auto group = [&](Op op, const auto& write_records) {
    const std::uint64_t start = summary.size();
    write_records();
    if (summary.size() > start)
      groups.push_back({op, summary_start + start, summary.size() - start});
  };
  group(Op::kSchema, [&] {
    for (const std::string& s : schema_records_) put_record(summary, Op::kSchema, s);
  });
  group(Op::kChannel, [&] {
    for (const std::string& c : channel_records_) put_record(summary, Op::kChannel, c);
  });
  group(Op::kStatistics, [&] {
    std::string content;
    put_u64(content, message_count_);
    put_u16(content, static_cast<std::uint16_t>(schema_records_.size()));
    put_u32(content, static_cast<std::uint32_t>(channel_records_.size()));
    put_u32(content, 0);  // attachments
    put_u32(content, static_cast<std::uint32_t>(metadata_.size()));
    put_u32(content, static_cast<std::uint32_t>(chunks_.size()));
    put_u64(content, start_time_);
    put_u64(content, end_time_);
    put_u32(content, static_cast<std::uint32_t>(channel_counts_.size() * 10));
    for (std::size_t id = 0; id < channel_counts_.size(); ++id) {
      put_u16(content, static_cast<std::uint16_t>(id));
      put_u64(content, channel_counts_[id]);
    }
    put_record(summary, Op::kStatistics, content);
  });
  group(Op::kChunkIndex, [&] {
    for (const ChunkIndexEntry& c : chunks_) {
      std::string content;
      put_u64(content, c.start_time);
      put_u64(content, c.end_time);
      put_u64(content, c.offset);
      put_u64(content, c.length);
      put_u32(content, static_cast<std::uint32_t>(c.message_index_offsets.size() * 10));
      for (const auto& [channel, offset] : c.message_index_offsets) {
        put_u16(content, channel);
        put_u64(content, offset);
      }
      put_u64(content, c.message_index_length);
      put_string(content, "");
      put_u64(content, c.size);  // compressed_size
      put_u64(content, c.size);  // uncompressed_size
      put_record(summary, Op::kChunkIndex, content);
    }
  });
  group(Op::kMetadataIndex, [&] {
    for (const MetadataIndexEntry& m : metadata_) {
      std::string content;
      put_u64(content, m.offset);
      put_u64(content, m.length);
      put_string(content, m.name);
      put_record(summary, Op::kMetadataIndex, content);
    }
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    std::string content;
    put_u8(content, static_cast<std::uint8_t>(g.op));
    put_u64(content, g.start);
    put_u64(content, g.length);
    put_record(summary, Op::kSummaryOffset, content);
  }
  // Footer: its CRC covers the summary, the summary offsets and the footer's
  // own bytes up to the CRC field.
  std::string footer;
  put_u8(footer, static_cast<std::uint8_t>(Op::kFooter));
  put_u64(footer, 8 + 8 + 4);
  put_u64(footer, summary_start);
  put_u64(footer, summary_offset_start);
  std::uint32_t crc = crc32(summary.data(), summary.size());
  crc = crc32(footer.data(), footer.size(), crc);
  put_u32(footer, crc);
  summary += footer;
  summary += kMagic;
  write_file(summary);

  if (::fsync(fd_) != 0) fail("fsync failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("close failed", errno);
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    throw std::runtime_error(path_ + ": cannot rename " + tmp_path_ +
                             " to it: " + std::strerror(error));
  }
  closed_ = true;
}

}  // namespace ffteleop::mcap
