// lab/export/recording_export: the stamp rules, the channel names and the
// merge order of export_mcap, and export_csv's raw values (docs/view.md
// "Export").
#include "lab/export/recording_export.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/edge/record/recording_writer.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kT0 =
    1'700'000'000'000'000'000;  // CLOCK_REALTIME in 2023: before any STOP event

std::uint64_t le(const std::string& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= std::uint64_t(std::uint8_t(b.at(at + i))) << (8 * i);
  return v;
}

struct Message {
  std::uint16_t channel;
  std::uint64_t log_time;
  std::uint64_t publish_time;
};

// The messages of an uncompressed MCAP file in file order, and its topics.
void read_mcap(const std::string& path, std::vector<Message>& messages,
               std::map<std::uint16_t, std::string>& topics) {
  std::ifstream in(path, std::ios::binary);
  const std::string file{std::istreambuf_iterator<char>(in), {}};
  const auto walk = [&](const std::string& bytes, std::size_t at, std::size_t end,
                        const auto& self) -> void {
    while (at < end) {
      const auto op = static_cast<std::uint8_t>(bytes.at(at));
      const std::uint64_t n = le(bytes, at + 1, 8);
      const std::size_t c = at + 9;
      if (op == 0x05) {
        messages.push_back({static_cast<std::uint16_t>(le(bytes, c, 2)), le(bytes, c + 6, 8),
                            le(bytes, c + 14, 8)});
      } else if (op == 0x04) {
        const auto id = static_cast<std::uint16_t>(le(bytes, c, 2));
        const std::uint64_t len = le(bytes, c + 4, 4);
        topics[id] = bytes.substr(c + 8, len);
      } else if (op == 0x06) {
        const std::uint64_t compression = le(bytes, c + 28, 4);
        const std::size_t records = c + 32 + compression + 8;
        self(bytes, records, records + le(bytes, c + 32 + compression, 8), self);
      } else if (op == 0x0f) {
        return;  // DataEnd: the summary repeats the channels
      }
      at = c + n;
    }
  };
  ASSERT_GT(file.size(), 16u);
  walk(file, 8, file.size() - 8, walk);
}

class RecordingExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("recording_export_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const {
    fs::create_directories((dir_ / name).parent_path());
    return (dir_ / name).string();
  }
  static RecordingHeader header(const char* role) {
    RecordingHeader h = this_process_header();
    h.role = role;
    h.controller = "tuning";
    h.start_realtime_ns = kT0;
    return h;
  }
  static RecordingWriterOptions sync() {
    RecordingWriterOptions o;
    o.synchronous = true;
    return o;
  }
  fs::path dir_;
};

TEST_F(RecordingExportTest, NonPositiveOwnStampIsALocatedError) {
  const std::string rec = path("slave.rec");
  {
    RecordingWriter w(rec, header("slave"), sync());
    w.event(kT0 + 1, EventKind::kStart);
    ReceivedCommandEntry e;
    e.command.seq = 1;
    e.command.stamp_ns = kT0;
    e.reception_stamp_ns = -5;
    w.command_received(e);
    w.close();
  }
  const std::string out = path("out.mcap");
  try {
    export_mcap({rec}, out);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(rec + ": record 2 (command_received, ending at byte "), std::string::npos)
        << what;
    EXPECT_NE(what.find("reception_stamp_ns -5 is not a positive"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp"));

  // CSV has signed columns: the raw values are kept.
  const ExportSummary csv = export_csv({rec}, path("csv"));
  std::ifstream in(dir_ / "csv" / "slave_command_received.csv");
  std::string head, row;
  std::getline(in, head);
  std::getline(in, row);
  EXPECT_EQ(row.substr(0, 3), "-5,");
}

TEST_F(RecordingExportTest, UnknownPublishTimeIsTheLogTime) {
  const std::string rec = path("slave.rec");
  {
    RecordingWriter w(rec, header("slave"), sync());
    ReceivedCommandEntry e;
    e.command.seq = 1;
    e.command.stamp_ns = 0;  // e.g. a rejected sample from a broken sender
    e.reception_stamp_ns = kT0 + 10;
    e.accepted = false;
    e.reject_reason = RejectReason::kStaleStamp;
    w.command_received(e);
    e.command.stamp_ns = kT0 + 3;
    e.reception_stamp_ns = kT0 + 20;
    w.command_received(e);
    w.close();
  }
  const std::string out = path("out.mcap");
  const ExportSummary s = export_mcap({rec}, out);
  std::vector<Message> messages;
  std::map<std::uint16_t, std::string> topics;
  read_mcap(out, messages, topics);
  std::vector<Message> received;
  for (const Message& m : messages) {
    if (topics.at(m.channel) == "/slave/command_received") received.push_back(m);
  }
  ASSERT_EQ(received.size(), 2u);
  EXPECT_EQ(received[0].log_time, std::uint64_t(kT0 + 10));
  EXPECT_EQ(received[0].publish_time, std::uint64_t(kT0 + 10));
  EXPECT_EQ(received[1].log_time, std::uint64_t(kT0 + 20));
  EXPECT_EQ(received[1].publish_time, std::uint64_t(kT0 + 3));
  // The slave's channels exist even when empty, the header has one message.
  std::map<std::string, std::uint64_t> counts;
  for (const ExportChannel& c : s.channels) counts[c.name] = c.messages;
  EXPECT_EQ(counts, (std::map<std::string, std::uint64_t>{{"/slave/header", 1},
                                                          {"/slave/command_received", 2},
                                                          {"/slave/state_sent", 0},
                                                          {"/slave/slave_step", 0},
                                                          {"/slave/event", 1}}));
  EXPECT_TRUE(s.warnings.empty());
}

TEST_F(RecordingExportTest, RecordingsMergeInLogTimeAndRepeatedRolesAreNamed) {
  // Two slaves with the same file name in different folders, interleaved in time.
  const std::string a = path("run-a/slave.rec");
  const std::string b = path("run-b/slave.rec");
  for (int r = 0; r < 2; ++r) {
    RecordingWriter w(r == 0 ? a : b, header("slave"), sync());
    for (int k = 0; k < 50; ++k) {
      SlaveStepEntry step;
      step.stamp_ns = kT0 + 1000 * k + 500 * r;
      w.slave_step(step);
    }
  }  // the destructor closes it (a STOP event)
  const std::string out = path("out.mcap");
  const ExportSummary s = export_mcap({a, b}, out);
  EXPECT_TRUE(s.warnings.empty());
  std::vector<Message> messages;
  std::map<std::uint16_t, std::string> topics;
  read_mcap(out, messages, topics);
  std::vector<std::string> order;
  std::uint64_t last = 0;
  for (const Message& m : messages) {
    if (!topics.at(m.channel).ends_with("/slave_step")) continue;
    EXPECT_GE(m.log_time, last);
    last = m.log_time;
    order.push_back(topics.at(m.channel));
  }
  ASSERT_EQ(order.size(), 100u);
  EXPECT_EQ(order[0], "/slave-run-a/slave_step");
  EXPECT_EQ(order[1], "/slave-run-b/slave_step");
}

TEST_F(RecordingExportTest, NotARecordingIsRefusedAndNothingIsWritten) {
  const std::string bogus = path("bogus.rec");
  std::ofstream(bogus) << "name: \"not a recording\"\n";
  const std::string out = path("out.mcap");
  EXPECT_THROW(export_mcap({bogus}, out), std::runtime_error);
  EXPECT_THROW(export_csv({bogus}, path("csv")), std::runtime_error);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir_ / "csv"));
  EXPECT_THROW(export_mcap({}, out), std::runtime_error);
}

TEST_F(RecordingExportTest, TheOutputCannotBeARecording) {
  const std::string rec = path("slave.rec");
  { RecordingWriter w(rec, header("slave"), sync()); }
  const auto size = fs::file_size(rec);
  try {
    export_mcap({rec}, rec);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is one of the recordings"), std::string::npos);
  }
  EXPECT_EQ(fs::file_size(rec), size);
  EXPECT_FALSE(fs::exists(rec + ".tmp"));
}

}  // namespace
}  // namespace ffteleop
