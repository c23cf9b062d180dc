// lab/export/mcap_writer: files parsed back by an independent minimal reader
// written here from the MCAP specification (record framing, the opcode
// sequence, chunk and summary CRCs, message indexes, summary offsets, footer).
#include "lab/export/mcap_writer.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ffteleop::mcap {
namespace {

namespace fs = std::filesystem;

// ------------------------------------------------------ the minimal reader

// Bitwise CRC-32 (reflected 0xEDB88320), independent of the writer's table.
std::uint32_t slow_crc32(std::string_view bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (const char ch : bytes) {
    crc ^= static_cast<std::uint8_t>(ch);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

class Cursor {
 public:
  explicit Cursor(std::string_view bytes) : bytes_(bytes) {}
  std::uint64_t le(int n) {
    need(n);
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint64_t(std::uint8_t(bytes_[pos_ + i])) << (8 * i);
    pos_ += n;
    return v;
  }
  std::string_view take(std::uint64_t n) {
    need(n);
    const std::string_view s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string_view str() { return take(le(4)); }
  std::map<std::string, std::string> string_map() {
    Cursor m(take(le(4)));
    std::map<std::string, std::string> out;
    while (!m.done()) {
      std::string k(m.str());
      out[k] = std::string(m.str());
    }
    return out;
  }
  bool done() const { return pos_ == bytes_.size(); }
  std::size_t pos() const { return pos_; }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes_.size() - pos_) throw std::runtime_error("read past the end");
  }
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

struct Rec {
  std::uint8_t op;
  std::uint64_t offset;  // of the opcode, from the start of the parsed range
  std::uint64_t length;  // of the whole record
  std::string_view content;
};

// Splits bytes into framed records (opcode, u64 length, content).
std::vector<Rec> records(std::string_view bytes) {
  std::vector<Rec> out;
  Cursor c(bytes);
  while (!c.done()) {
    const std::uint64_t at = c.pos();
    const auto op = static_cast<std::uint8_t>(c.le(1));
    const std::uint64_t n = c.le(8);
    out.push_back({op, at, 9 + n, c.take(n)});
  }
  return out;
}

struct ParsedMessage {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time;
  std::uint64_t publish_time;
  std::string data;
};

struct Parsed {
  std::string profile, library;
  std::map<std::uint16_t, std::string> schema_names;
  std::map<std::uint16_t, std::string> topics;
  std::map<std::uint16_t, std::uint16_t> channel_schema;
  std::vector<ParsedMessage> messages;  // in file order
  std::size_t chunks = 0;
  std::vector<std::string> data_ops;  // opcode sequence of the data section, as letters
  std::map<std::string, std::map<std::string, std::string>> metadata;
  std::uint64_t stat_messages = 0, stat_chunks = 0, stat_start = 0, stat_end = 0;
  std::uint32_t stat_channels = 0, stat_metadata = 0;
  std::uint16_t stat_schemas = 0;
  std::map<std::uint16_t, std::uint64_t> stat_counts;
  std::size_t summary_channels = 0, summary_schemas = 0, chunk_indexes = 0;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

ParsedMessage parse_message(std::string_view content) {
  Cursor m(content);
  ParsedMessage msg;
  msg.channel = static_cast<std::uint16_t>(m.le(2));
  msg.sequence = static_cast<std::uint32_t>(m.le(4));
  msg.log_time = m.le(8);
  msg.publish_time = m.le(8);
  msg.data = std::string(m.take(content.size() - m.pos()));
  return msg;
}

// Parses and checks a whole file; gtest failures for every violation.
Parsed parse(const std::string& path) {
  Parsed p;
  const std::string file = read_file(path);
  const std::string_view magic("\x89MCAP0\r\n", 8);
  EXPECT_GE(file.size(), 16u);
  EXPECT_EQ(std::string_view(file).substr(0, 8), magic);
  EXPECT_EQ(std::string_view(file).substr(file.size() - 8), magic);
  const std::string_view body = std::string_view(file).substr(8, file.size() - 16);
  const std::vector<Rec> all = records(body);
  EXPECT_GE(all.size(), 3u);
  // Offsets in the file, not in `body`.
  const auto file_offset = [](const Rec& r) { return r.offset + 8; };

  // Footer: the last record.
  const Rec& footer = all.back();
  EXPECT_EQ(footer.op, 0x02);
  Cursor f(footer.content);
  const std::uint64_t summary_start = f.le(8);
  const std::uint64_t summary_offset_start = f.le(8);
  const auto summary_crc = static_cast<std::uint32_t>(f.le(4));
  EXPECT_TRUE(f.done());
  const std::uint64_t footer_at = file_offset(footer);
  EXPECT_EQ(
      slow_crc32(std::string_view(file).substr(summary_start, footer_at + 9 + 16 - summary_start)),
      summary_crc);

  // Header first.
  EXPECT_EQ(all.front().op, 0x01);
  Cursor h(all.front().content);
  p.profile = h.str();
  p.library = h.str();

  // The data section: up to and including DataEnd.
  std::size_t i = 1;
  std::map<std::uint64_t, const Rec*> by_offset;
  for (const Rec& r : all) by_offset[file_offset(r)] = &r;
  std::map<std::uint64_t, std::map<std::uint16_t, std::uint64_t>> index_offsets_seen;
  for (; i < all.size() && all[i].op != 0x0f; ++i) {
    const Rec& r = all[i];
    switch (r.op) {
      case 0x03: {
        p.data_ops.push_back("S");
        Cursor s(r.content);
        const auto id = static_cast<std::uint16_t>(s.le(2));
        p.schema_names[id] = std::string(s.str());
        EXPECT_EQ(s.str(), "protobuf");
        s.str();
        EXPECT_TRUE(s.done());
        break;
      }
      case 0x04: {
        p.data_ops.push_back("C");
        Cursor c(r.content);
        const auto id = static_cast<std::uint16_t>(c.le(2));
        p.channel_schema[id] = static_cast<std::uint16_t>(c.le(2));
        EXPECT_TRUE(p.schema_names.count(p.channel_schema[id])) << "channel before its schema";
        p.topics[id] = std::string(c.str());
        c.str();
        c.string_map();
        EXPECT_TRUE(c.done());
        break;
      }
      case 0x0c: {
        p.data_ops.push_back("D");
        Cursor m(r.content);
        std::string name(m.str());
        p.metadata[name] = m.string_map();
        break;
      }
      case 0x06: {
        p.data_ops.push_back("K");
        ++p.chunks;
        Cursor c(r.content);
        const std::uint64_t start = c.le(8), end = c.le(8), size = c.le(8);
        const auto crc = static_cast<std::uint32_t>(c.le(4));
        EXPECT_EQ(c.str(), "");
        const std::string_view chunk = c.take(c.le(8));
        EXPECT_TRUE(c.done());
        EXPECT_EQ(chunk.size(), size);
        EXPECT_EQ(slow_crc32(chunk), crc) << "chunk CRC";
        std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> actual;
        std::uint64_t lo = UINT64_MAX, hi = 0;
        for (const Rec& inner : records(chunk)) {
          if (inner.op == 0x05) {
            ParsedMessage m = parse_message(inner.content);
            EXPECT_TRUE(p.topics.count(m.channel)) << "message before its channel";
            actual[m.channel].emplace_back(m.log_time, inner.offset);
            lo = std::min(lo, m.log_time);
            hi = std::max(hi, m.log_time);
            p.messages.push_back(std::move(m));
          } else if (inner.op == 0x04) {
            Cursor cc(inner.content);
            const auto id = static_cast<std::uint16_t>(cc.le(2));
            p.channel_schema[id] = static_cast<std::uint16_t>(cc.le(2));
            p.topics[id] = std::string(cc.str());
          } else {
            EXPECT_EQ(inner.op, 0x03) << "unexpected record in a chunk";
          }
        }
        EXPECT_EQ(start, lo);
        EXPECT_EQ(end, hi);
        // Its message indexes follow it, one per channel with messages in it.
        std::size_t j = i + 1;
        std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> indexed;
        for (; j < all.size() && all[j].op == 0x07; ++j) {
          p.data_ops.push_back("I");
          Cursor x(all[j].content);
          const auto channel = static_cast<std::uint16_t>(x.le(2));
          index_offsets_seen[file_offset(r)][channel] = file_offset(all[j]);
          Cursor entries(x.take(x.le(4)));
          while (!entries.done()) {
            const std::uint64_t t = entries.le(8);
            const std::uint64_t off = entries.le(8);
            indexed[channel].emplace_back(t, off);
          }
          EXPECT_TRUE(x.done());
        }
        EXPECT_EQ(indexed, actual) << "message index of the chunk at " << file_offset(r);
        i = j - 1;
        break;
      }
      default:
        ADD_FAILURE() << "unexpected opcode " << int(r.op) << " in the data section";
    }
  }
  EXPECT_LT(i, all.size());
  if (i >= all.size()) return p;
  {
    const Rec& data_end = all[i];
    Cursor d(data_end.content);
    EXPECT_EQ(d.le(4), slow_crc32(std::string_view(file).substr(0, file_offset(data_end))))
        << "data section CRC";
  }
  // The summary section starts right after DataEnd.
  ++i;
  EXPECT_EQ(summary_start, file_offset(all[i]));
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> groups;  // op -> start, length
  std::uint8_t last_op = 0;
  for (; i + 1 < all.size(); ++i) {
    const Rec& r = all[i];
    Cursor c(r.content);
    if (file_offset(r) < summary_offset_start) {
      if (r.op != last_op) {
        EXPECT_FALSE(groups.count(r.op)) << "group of opcode " << int(r.op) << " split";
        groups[r.op] = {file_offset(r), 0};
        last_op = r.op;
      }
      groups[r.op].second += r.length;
    }
    switch (r.op) {
      case 0x03:
        ++p.summary_schemas;
        break;
      case 0x04:
        ++p.summary_channels;
        break;
      case 0x0b: {
        p.stat_messages = c.le(8);
        p.stat_schemas = static_cast<std::uint16_t>(c.le(2));
        p.stat_channels = static_cast<std::uint32_t>(c.le(4));
        EXPECT_EQ(c.le(4), 0u);  // attachments
        p.stat_metadata = static_cast<std::uint32_t>(c.le(4));
        p.stat_chunks = c.le(4);
        p.stat_start = c.le(8);
        p.stat_end = c.le(8);
        Cursor counts(c.take(c.le(4)));
        while (!counts.done()) {
          const auto id = static_cast<std::uint16_t>(counts.le(2));
          p.stat_counts[id] = counts.le(8);
        }
        EXPECT_TRUE(c.done());
        break;
      }
      case 0x08: {
        ++p.chunk_indexes;
        const std::uint64_t start = c.le(8), end = c.le(8), at = c.le(8), length = c.le(8);
        if (!by_offset.count(at)) {
          ADD_FAILURE() << "chunk index points at no record";
          break;
        }
        const Rec& chunk = *by_offset.at(at);
        EXPECT_EQ(chunk.op, 0x06);
        EXPECT_EQ(chunk.length, length);
        Cursor ch(chunk.content);
        EXPECT_EQ(ch.le(8), start);
        EXPECT_EQ(ch.le(8), end);
        std::map<std::uint16_t, std::uint64_t> offsets;
        Cursor m(c.take(c.le(4)));
        while (!m.done()) {
          const auto id = static_cast<std::uint16_t>(m.le(2));
          offsets[id] = m.le(8);
        }
        EXPECT_EQ(offsets, index_offsets_seen[at]);
        const std::uint64_t index_length = c.le(8);
        std::uint64_t sum = 0;
        for (const auto& [id, off] : offsets) sum += by_offset.at(off)->length;
        EXPECT_EQ(index_length, sum);
        EXPECT_EQ(c.str(), "");
        const std::uint64_t compressed = c.le(8), uncompressed = c.le(8);
        EXPECT_EQ(compressed, uncompressed);
        EXPECT_EQ(length, 9 + 8 + 8 + 8 + 4 + 4 + 8 + uncompressed);
        EXPECT_TRUE(c.done());
        break;
      }
      case 0x0d: {
        const std::uint64_t at = c.le(8), length = c.le(8);
        if (!by_offset.count(at)) {
          ADD_FAILURE() << "metadata index points at no record";
          break;
        }
        EXPECT_EQ(by_offset.at(at)->op, 0x0c);
        EXPECT_EQ(by_offset.at(at)->length, length);
        Cursor md(by_offset.at(at)->content);
        EXPECT_EQ(md.str(), c.str());
        break;
      }
      case 0x0e: {
        EXPECT_GE(file_offset(r), summary_offset_start);
        const auto op = static_cast<std::uint8_t>(c.le(1));
        const std::uint64_t start = c.le(8), length = c.le(8);
        if (!groups.count(op)) {
          ADD_FAILURE() << "summary offset for a missing group " << int(op);
          break;
        }
        EXPECT_EQ(groups[op].first, start);
        EXPECT_EQ(groups[op].second, length);
        groups.erase(op);
        break;
      }
      default:
        ADD_FAILURE() << "unexpected opcode " << int(r.op) << " in the summary";
    }
  }
  EXPECT_TRUE(groups.empty()) << "a summary group without its summary offset";
  return p;
}

// ------------------------------------------------------------------ tests

class McapWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mcap_writer_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST(McapCrc, CheckValue) {
  EXPECT_EQ(crc32("123456789", 9), 0xcbf43926u);
  EXPECT_EQ(crc32("56789", 5, crc32("1234", 4)), 0xcbf43926u);  // running
  EXPECT_EQ(slow_crc32("123456789"), 0xcbf43926u);
}

TEST_F(McapWriterTest, SmallFileParsesBack) {
  const std::string file = path("small.mcap");
  {
    Writer w(file, {.profile = "", .library = "ffteleop test"});
    const std::uint16_t s1 = w.add_schema("pkg.A", "protobuf", "schema-a");
    const std::uint16_t s2 = w.add_schema("pkg.B", "protobuf", std::string("b\0b", 3));
    EXPECT_EQ(s1, 1);
    EXPECT_EQ(s2, 2);
    const std::uint16_t a = w.add_channel(s1, "/a", "protobuf", {{"k", "v"}});
    const std::uint16_t b = w.add_channel(s2, "/b", "protobuf");
    const std::uint16_t empty = w.add_channel(s1, "/empty", "protobuf");
    w.add_metadata("ffteleop.test", {{"z", "last"}, {"a", "first"}});
    w.write_message(a, 100, 90, "one");
    w.write_message(b, 105, 105, std::string("\0two", 4));
    w.write_message(a, 103, 95, "three");  // out of order: log times need not be sorted
    EXPECT_EQ(w.message_count(a), 2u);
    EXPECT_EQ(w.message_count(empty), 0u);
    EXPECT_TRUE(fs::exists(file + ".tmp"));
    EXPECT_FALSE(fs::exists(file));
    w.close();
  }
  EXPECT_FALSE(fs::exists(file + ".tmp"));
  const Parsed p = parse(file);
  EXPECT_EQ(p.profile, "");
  EXPECT_EQ(p.library, "ffteleop test");
  EXPECT_EQ((std::vector<std::string>{"S", "S", "C", "C", "C", "D", "K", "I", "I"}), p.data_ops);
  ASSERT_EQ(p.messages.size(), 3u);
  EXPECT_EQ(p.messages[0].data, "one");
  EXPECT_EQ(p.messages[0].sequence, 0u);
  EXPECT_EQ(p.messages[0].publish_time, 90u);
  EXPECT_EQ(p.messages[1].data, std::string("\0two", 4));
  EXPECT_EQ(p.messages[1].sequence, 0u);  // per channel
  EXPECT_EQ(p.messages[2].sequence, 1u);
  EXPECT_EQ(p.topics.at(2), "/empty");
  EXPECT_EQ(p.metadata.at("ffteleop.test").at("a"), "first");
  EXPECT_EQ(p.stat_messages, 3u);
  EXPECT_EQ(p.stat_schemas, 2);
  EXPECT_EQ(p.stat_channels, 3u);
  EXPECT_EQ(p.stat_metadata, 1u);
  EXPECT_EQ(p.stat_chunks, 1u);
  EXPECT_EQ(p.stat_start, 100u);
  EXPECT_EQ(p.stat_end, 105u);
  EXPECT_EQ(p.stat_counts, (std::map<std::uint16_t, std::uint64_t>{{0, 2}, {1, 1}, {2, 0}}));
  EXPECT_EQ(p.summary_schemas, 2u);
  EXPECT_EQ(p.summary_channels, 3u);
  EXPECT_EQ(p.chunk_indexes, 1u);
}

TEST_F(McapWriterTest, EmptyFileHasNoChunks) {
  const std::string file = path("empty.mcap");
  {
    Writer w(file, {.profile = "", .library = "x"});
    w.add_channel(w.add_schema("pkg.A", "protobuf", "s"), "/nothing", "protobuf");
    w.close();
  }
  const Parsed p = parse(file);
  EXPECT_EQ(p.chunks, 0u);
  EXPECT_EQ(p.stat_messages, 0u);
  EXPECT_EQ(p.stat_counts.at(0), 0u);
  EXPECT_EQ(p.summary_channels, 1u);
}

TEST_F(McapWriterTest, ManyChunksStreamWithIndexes) {
  const std::string file = path("many.mcap");
  constexpr int kMessages = 5000;
  {
    Writer w(file, {.profile = "", .library = "x", .chunk_size = 4096});
    const std::uint16_t s = w.add_schema("pkg.A", "protobuf", "s");
    const std::uint16_t c0 = w.add_channel(s, "/c0", "protobuf");
    const std::uint16_t c1 = w.add_channel(s, "/c1", "protobuf");
    for (int k = 0; k < kMessages; ++k) {
      w.write_message(k % 3 == 0 ? c1 : c0, 1'000'000'000ull + k, 7,
                      "payload-" + std::to_string(k));
      // A late channel lands inside the open chunk, before its messages.
      if (k == 2500) {
        const std::uint16_t late = w.add_channel(s, "/late", "protobuf");
        w.write_message(late, 1'000'000'000ull + k, 7, "late");
      }
    }
    w.close();
  }
  const Parsed p = parse(file);
  EXPECT_GT(p.chunks, 20u);
  EXPECT_EQ(p.stat_chunks, p.chunks);
  EXPECT_EQ(p.chunk_indexes, p.chunks);
  ASSERT_EQ(p.messages.size(), kMessages + 1u);
  EXPECT_EQ(p.stat_counts.at(2), 1u);
  EXPECT_EQ(p.topics.at(2), "/late");
  // Sequences count per channel, in file order.
  std::map<std::uint16_t, std::uint32_t> next;
  for (const ParsedMessage& m : p.messages) EXPECT_EQ(m.sequence, next[m.channel]++);
  EXPECT_EQ(next[0] + next[1], static_cast<std::uint32_t>(kMessages));
}

TEST_F(McapWriterTest, SameCallsSameBytes) {
  const auto write = [&](const std::string& file) {
    Writer w(file, {.profile = "", .library = "x", .chunk_size = 100});
    const std::uint16_t c = w.add_channel(w.add_schema("pkg.A", "protobuf", "s"), "/c", "protobuf");
    w.add_metadata("m", {{"k", "v"}});
    for (int k = 0; k < 100; ++k) w.write_message(c, 10 + k, 10 + k, std::string(k, 'x'));
    w.close();
  };
  write(path("one.mcap"));
  write(path("two.mcap"));
  EXPECT_EQ(read_file(path("one.mcap")), read_file(path("two.mcap")));
}

TEST_F(McapWriterTest, AbandonedWriterLeavesNothing) {
  const std::string file = path("abandoned.mcap");
  {
    Writer w(file, {.profile = "", .library = "x"});
    w.write_message(w.add_channel(0, "/c", "raw"), 1, 1, "x");
  }  // no close(): an error path
  EXPECT_FALSE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST_F(McapWriterTest, UnwritablePlaceIsAClearError) {
  const std::string file = path("no-such-dir/x.mcap");
  try {
    Writer w(file, {.profile = "", .library = "x"});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file + ".tmp"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(file));
}

TEST_F(McapWriterTest, FullDiskIsAnErrorAndLeavesNothing) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  // /dev/full accepts open and fails every write with ENOSPC; the writer's
  // tmp file is a symlink to it.
  const std::string file = path("full.mcap");
  fs::create_symlink("/dev/full", file + ".tmp");
  try {
    Writer w(file, {.profile = "", .library = "x"});
    const std::uint16_t c = w.add_channel(0, "/c", "raw");
    for (int k = 0; k < 100'000; ++k) w.write_message(c, k + 1, k + 1, std::string(100, 'x'));
    w.close();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace ffteleop::mcap
