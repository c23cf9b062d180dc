#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/edge/record/record_codec.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "common/edge/record/recording_writer.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------- sample data
// Every field gets a distinct value, so that a field written into another's
// place is caught.

ForceCommand command(int i) {
  return {static_cast<std::uint64_t>(i + 1),
          1'700'000'000'000'000'000 + i * 1'000'000,
          0.001 * i + 0.1,
          -0.002 * i + 0.2,
          0.003 * i + 0.3,
          i % 2 ? OperatorPhase::kPush : OperatorPhase::kMove};
}

SlaveState state(int i) {
  SlaveState s;
  s.seq = static_cast<std::uint64_t>(i + 7);
  s.stamp_ns = 1'700'000'000'000'000'000 + i * 1'000'000 + 3;
  s.command_seq = static_cast<std::uint64_t>(i + 2);
  s.command_stamp_ns = 1'700'000'000'000'000'000 + i * 1'000'000 - 5;
  s.position_m = 1e-3 * i + 1.1;
  s.velocity_mps = 1e-3 * i + 1.2;
  s.acceleration_mps2 = 1e-3 * i + 1.3;
  s.measured_force_n = 1e-3 * i + 1.4;
  s.control_force_n = 1e-3 * i + 1.5;
  s.desired_force_n = 1e-3 * i + 1.6;
  s.status = static_cast<SlaveStatus>(i % 3);
  return s;
}

SlaveStepEntry step(int i) {
  SlaveStepEntry e;
  e.stamp_ns = 1'700'000'000'000'000'000 + i * 1'000'000 + 11;
  e.out = {2.1 + i, 2.2 + i, 2.3 + i, 2.4 + i, 2.5 + i, 2.6 + i, {2.7 + i, 2.8 + i, 2.9 + i}};
  e.applied = command(i + 100);
  e.status = static_cast<SlaveStatus>((i + 1) % 3);
  e.hold_factor = 0.5 + 0.001 * i;
  const double diagnostics[] = {3.1 + i, 3.2 + i, 3.3 + i, 3.4 + i, 3.5 + i, 3.6 + i};
  e.diagnostics.assign(std::span<const double>(diagnostics, i % 7));  // 0 to 6 values
  return e;
}

ReceivedCommandEntry received_command(int i) {
  return {command(i), 1'700'000'000'000'000'000 + i * 1'000'000 + 1,
          1'700'000'000'100'000'000 + i * 1'000'000 + 2, i % 5 != 0,
          i % 5 != 0 ? RejectReason::kNone : static_cast<RejectReason>(1 + i % 4)};
}

ReceivedStateEntry received_state(int i) {
  return {state(i), 1'700'000'000'000'000'000 + i * 1'000'000 + 21,
          1'700'000'000'100'000'000 + i * 1'000'000 + 22, i % 7 != 0,
          i % 7 != 0 ? RejectReason::kNone : RejectReason::kOldOrDuplicateSeq};
}

EventEntry event(int i) {
  return {1'700'000'000'000'000'000 + i * 1'000'000 + 31,
          static_cast<EventKind>(3 + i % 11),  // neither START nor STOP
          0.25 * i, "event " + std::to_string(i) + " ümlaut"};
}

// One record of each kind per i, in a fixed order.
RecordBody body(int index) {
  const int i = index / 6;
  switch (index % 6) {
    case 0:
      return SentCommandEntry{command(i), 1'700'000'000'000'000'000 + i * 1'000'000 + 41};
    case 1:
      return received_command(i);
    case 2:
      return SentStateEntry{state(i)};
    case 3:
      return received_state(i);
    case 4:
      return step(i);
    default:
      return event(i);
  }
}

bool push(RecordingWriter& w, const RecordBody& b) {
  return std::visit(
      [&w](const auto& e) {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, SentCommandEntry>) {
          return w.command_sent(e.command, e.send_stamp_ns);
        } else if constexpr (std::is_same_v<T, ReceivedCommandEntry>) {
          return w.command_received(e);
        } else if constexpr (std::is_same_v<T, SentStateEntry>) {
          return w.state_sent(e.state);
        } else if constexpr (std::is_same_v<T, ReceivedStateEntry>) {
          return w.state_received(e);
        } else if constexpr (std::is_same_v<T, SlaveStepEntry>) {
          return w.slave_step(e);
        } else {
          return w.event(e.stamp_ns, e.kind, e.value, e.detail);
        }
      },
      b);
}

RecordingHeader header() {
  RecordingHeader h = this_process_header();
  h.role = "slave";
  h.controller = "tuning";
  h.scenario_text = "name: \"paper\"\nsimulation {\n  duration_s: 60\n}\n";
  h.loop_period_ns = 1'000'000;
  h.command_line = "ffteleop-slave --controller tuning --set name=two words";
  h.argv = {"ffteleop-slave", "--controller", "tuning", "--set", "name=two words"};
  h.diagnostic_names = {"s_mps", "z_n"};
  h.diagnostic_units = {"m/s", "N"};
  return h;
}

// ---------------------------------------------------------------- comparisons

void expect_equal(const ForceCommand& a, const ForceCommand& b) {
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.force_n, b.force_n);
  EXPECT_EQ(a.force_dot_nps, b.force_dot_nps);
  EXPECT_EQ(a.force_ddot_nps2, b.force_ddot_nps2);
  EXPECT_EQ(a.phase, b.phase);
}

void expect_equal(const SlaveState& a, const SlaveState& b) {
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.command_seq, b.command_seq);
  EXPECT_EQ(a.command_stamp_ns, b.command_stamp_ns);
  EXPECT_EQ(a.position_m, b.position_m);
  EXPECT_EQ(a.velocity_mps, b.velocity_mps);
  EXPECT_EQ(a.acceleration_mps2, b.acceleration_mps2);
  EXPECT_EQ(a.measured_force_n, b.measured_force_n);
  EXPECT_EQ(a.control_force_n, b.control_force_n);
  EXPECT_EQ(a.desired_force_n, b.desired_force_n);
  EXPECT_EQ(a.status, b.status);
}

void expect_equal(const SentCommandEntry& a, const SentCommandEntry& b) {
  expect_equal(a.command, b.command);
  EXPECT_EQ(a.send_stamp_ns, b.send_stamp_ns);
}

void expect_equal(const ReceivedCommandEntry& a, const ReceivedCommandEntry& b) {
  expect_equal(a.command, b.command);
  EXPECT_EQ(a.source_stamp_ns, b.source_stamp_ns);
  EXPECT_EQ(a.reception_stamp_ns, b.reception_stamp_ns);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_EQ(a.reject_reason, b.reject_reason);
}

void expect_equal(const SentStateEntry& a, const SentStateEntry& b) {
  expect_equal(a.state, b.state);
}

void expect_equal(const ReceivedStateEntry& a, const ReceivedStateEntry& b) {
  expect_equal(a.state, b.state);
  EXPECT_EQ(a.source_stamp_ns, b.source_stamp_ns);
  EXPECT_EQ(a.reception_stamp_ns, b.reception_stamp_ns);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_EQ(a.reject_reason, b.reject_reason);
}

void expect_equal(const SlaveStepEntry& a, const SlaveStepEntry& b) {
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.out.position_m, b.out.position_m);
  EXPECT_EQ(a.out.velocity_mps, b.out.velocity_mps);
  EXPECT_EQ(a.out.acceleration_mps2, b.out.acceleration_mps2);
  EXPECT_EQ(a.out.measured_force_n, b.out.measured_force_n);
  EXPECT_EQ(a.out.control_force_n, b.out.control_force_n);
  EXPECT_EQ(a.out.control_force_dot_nps, b.out.control_force_dot_nps);
  EXPECT_EQ(a.out.desired.force_n, b.out.desired.force_n);
  EXPECT_EQ(a.out.desired.force_dot_nps, b.out.desired.force_dot_nps);
  EXPECT_EQ(a.out.desired.force_ddot_nps2, b.out.desired.force_ddot_nps2);
  expect_equal(a.applied, b.applied);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.hold_factor, b.hold_factor);
  ASSERT_EQ(a.diagnostics.count, b.diagnostics.count);
  for (std::size_t i = 0; i < a.diagnostics.count; ++i) {
    EXPECT_EQ(a.diagnostics.values[i], b.diagnostics.values[i]);
  }
  EXPECT_FALSE(b.diagnostics.legacy);
}

void expect_equal(const EventEntry& a, const EventEntry& b) {
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.detail, b.detail);
}

void expect_equal(const RecordBody& a, const RecordBody& b) {
  ASSERT_EQ(a.index(), b.index());
  std::visit([&b](const auto& x) { expect_equal(x, std::get<std::decay_t<decltype(x)>>(b)); }, a);
}

void expect_equal(const RecordingHeader& a, const RecordingHeader& b) {
  EXPECT_EQ(a.role, b.role);
  EXPECT_EQ(a.controller, b.controller);
  EXPECT_EQ(a.scenario_text, b.scenario_text);
  EXPECT_EQ(a.ffteleop_version, b.ffteleop_version);
  EXPECT_EQ(a.host, b.host);
  EXPECT_EQ(a.pid, b.pid);
  EXPECT_EQ(a.start_realtime_ns, b.start_realtime_ns);
  EXPECT_EQ(a.loop_period_ns, b.loop_period_ns);
  EXPECT_EQ(a.command_line, b.command_line);
  EXPECT_EQ(a.argv, b.argv);
  EXPECT_EQ(a.diagnostic_names, b.diagnostic_names);
  EXPECT_EQ(a.diagnostic_units, b.diagnostic_units);
  EXPECT_EQ(b.format_version, kRecordingFormatVersion);
}

const EventEntry* as_event(const RecordBody& b) { return std::get_if<EventEntry>(&b); }

// ---------------------------------------------------------------- fixture

class Recordings : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name() + "." +
                       std::to_string(::getpid());
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::path(::testing::TempDir()) / name;
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name = "run.ffrec") const { return (dir_ / name).string(); }

  static std::string read_bytes(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  static void write_bytes(const std::string& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }

  // Writes `count` records synchronously; returns the start offset of every
  // record after the header, and of the end of the file last.
  std::vector<std::uint64_t> write_sync(const std::string& file, int count) {
    RecordingWriterOptions options;
    options.synchronous = true;
    RecordingWriter w(file, header(), options);
    for (int k = 0; k < count; ++k) EXPECT_TRUE(push(w, body(k)));
    w.close();
    RecordingReader r(file);
    std::vector<std::uint64_t> offsets;
    do {
      offsets.push_back(r.offset());
    } while (r.next());
    EXPECT_EQ(r.stop_reason(), ReadStop::kEndOfFile) << r.stop_detail();
    return offsets;
  }

  // Reads what it can; checks it is `expected` records, the first ones of
  // body() and maybe the writer's STOP.
  static std::unique_ptr<RecordingReader> read_expecting(const std::string& file,
                                                         std::size_t expected) {
    auto reader = std::make_unique<RecordingReader>(file);
    std::size_t n = 0;
    while (auto b = reader->next()) {
      const EventEntry* e = as_event(*b);
      if (n < expected && !(e && e->kind == EventKind::kStop)) {
        expect_equal(body(static_cast<int>(n)), *b);
      }
      ++n;
    }
    EXPECT_EQ(n, expected) << reader->stop_detail();
    EXPECT_EQ(reader->records_read(), expected + 1);
    return reader;
  }

  fs::path dir_;
};

// ---------------------------------------------------------------- tests

TEST(RecordCodec, Crc32cOfTheCheckString) {
  EXPECT_EQ(record_codec::crc32c("123456789", 9), 0xe3069283u);
}

TEST_F(Recordings, EveryKindRoundTripsThroughTheAsyncWriter) {
  constexpr int kRecords = 6 * 500;
  const RecordingHeader h = header();
  {
    RecordingWriter w(path(), h);
    for (int k = 0; k < kRecords; ++k) ASSERT_TRUE(push(w, body(k)));
    w.close();
    EXPECT_EQ(w.dropped(), 0u);
  }
  RecordingReader r(path());
  expect_equal(h, r.header());
  for (int k = 0; k < kRecords; ++k) {
    const auto b = r.next();
    ASSERT_TRUE(b) << "record " << k << ": " << r.stop_detail();
    expect_equal(body(k), *b);
  }
  const auto stop = r.next();
  ASSERT_TRUE(stop && as_event(*stop));
  EXPECT_EQ(as_event(*stop)->kind, EventKind::kStop);
  EXPECT_EQ(as_event(*stop)->value, 0.0);
  EXPECT_FALSE(r.next());
  EXPECT_EQ(r.stop_reason(), ReadStop::kEndOfFile);
  EXPECT_EQ(r.stop_offset(), fs::file_size(path()));
  EXPECT_EQ(r.records_read(), 1u + kRecords + 1u);
}

TEST_F(Recordings, SynchronousWriterWritesTheSameFormat) {
  const std::vector<std::uint64_t> offsets = write_sync(path(), 60);
  const Recording rec = read_recording(path());
  EXPECT_EQ(rec.records_read, 1u + 60u + 1u);
  EXPECT_EQ(rec.slave_steps.size(), 10u);
  EXPECT_EQ(rec.events.size(), 11u);  // 10 and STOP
  EXPECT_EQ(rec.stop, ReadStop::kEndOfFile);
  EXPECT_EQ(offsets.back(), fs::file_size(path()));
}

TEST_F(Recordings, ARecordIsVisibleWithin100msWithoutClose) {
  RecordingWriter w(path(), header());
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_for(milliseconds(30));  // let the writer settle into its period
    const auto pushed = Clock::now();
    ASSERT_TRUE(w.event(realtime_now_ns(), EventKind::kInfo, round, "visible?"));
    std::size_t seen = 0;
    while (Clock::now() - pushed < milliseconds(100)) {
      seen = read_recording(path()).events.size();
      if (seen == static_cast<std::size_t>(round + 1)) break;
      std::this_thread::sleep_for(milliseconds(1));
    }
    EXPECT_EQ(seen, static_cast<std::size_t>(round + 1))
        << "round " << round << ": not in the file 100 ms after the push";
  }
}

TEST_F(Recordings, FlushPutsEverythingPushedInTheFile) {
  RecordingWriterOptions options;
  options.drain_period = milliseconds(10'000);  // only flush() drains
  RecordingWriter w(path(), header(), options);
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(push(w, body(k)));
  w.flush();
  EXPECT_EQ(read_recording(path()).records_read, 101u);
}

TEST_F(Recordings, TruncationAtEveryByteOfTheLastThreeRecords) {
  const std::string full = path("full.ffrec");
  const std::vector<std::uint64_t> offsets = write_sync(full, 40);  // + STOP
  const std::string bytes = read_bytes(full);
  const std::size_t records = offsets.size() - 1;  // after the header, STOP included
  ASSERT_EQ(records, 41u);
  const std::string cut_file = path("cut.ffrec");
  for (std::size_t first = records - 3; first < records; ++first) {
    for (std::uint64_t cut = offsets[first]; cut < offsets[first + 1]; ++cut) {
      SCOPED_TRACE("cut at byte " + std::to_string(cut));
      write_bytes(cut_file, bytes.substr(0, cut));
      const auto r = read_expecting(cut_file, first);
      EXPECT_EQ(r->stop_offset(), offsets[first]);
      if (cut == offsets[first]) {
        EXPECT_EQ(r->stop_reason(), ReadStop::kEndOfFile);
      } else {
        EXPECT_EQ(r->stop_reason(), ReadStop::kTruncated) << r->stop_detail();
        EXPECT_NE(r->stop_detail().find("at byte " + std::to_string(offsets[first])),
                  std::string::npos)
            << r->stop_detail();
      }
    }
  }
}

TEST_F(Recordings, AFlippedByteStopsReadingAtItsRecord) {
  const std::string full = path("full.ffrec");
  const std::vector<std::uint64_t> offsets = write_sync(full, 120);
  const std::string bytes = read_bytes(full);
  const std::size_t damaged = 28;  // a SlaveStep (28 % 6 == 4), far from the end
  ASSERT_TRUE(std::holds_alternative<SlaveStepEntry>(body(damaged)));
  const std::string file = path("flipped.ffrec");
  for (std::uint64_t at = offsets[damaged]; at < offsets[damaged + 1]; ++at) {
    SCOPED_TRACE("byte " + std::to_string(at));
    std::string copy = bytes;
    copy[at] = static_cast<char>(copy[at] ^ 0x5a);
    write_bytes(file, copy);
    const auto r = read_expecting(file, damaged);
    EXPECT_EQ(r->stop_offset(), offsets[damaged]);
    // The length prefix is the first two bytes: a longer length may run past
    // the end of the file, which reads as truncation.
    if (at >= offsets[damaged] + 2) {
      EXPECT_EQ(r->stop_reason(), ReadStop::kCorrupt) << r->stop_detail();
    } else {
      EXPECT_TRUE(r->stop_reason() == ReadStop::kCorrupt ||
                  r->stop_reason() == ReadStop::kTruncated)
          << r->stop_detail();
    }
  }
}

TEST_F(Recordings, GarbageAfterTheLastRecordIsReportedAsCorrupt) {
  const std::string full = path("full.ffrec");
  const std::vector<std::uint64_t> offsets = write_sync(full, 30);
  const std::string bytes = read_bytes(full);

  record::Record unchecked;  // a well-formed record without its checksum
  unchecked.mutable_event()->set_detail("no crc");
  std::string unchecked_bytes;
  unchecked_bytes += static_cast<char>(unchecked.ByteSizeLong());
  unchecked_bytes += unchecked.SerializeAsString();

  record::Record second_header;
  record_codec::to_proto(header(), *second_header.mutable_header());
  std::string header_bytes;
  record_codec::append_record(second_header, header_bytes);

  const std::vector<std::string> garbage = {
      std::string("\x05hello world", 12),  // a short "record" without checksum
      std::string(11, '\xff'),             // a length prefix that never ends
      std::string(16, '\0'),               // zero-length records (a file system's zero fill)
      std::string("\xff\xff\xff\x7f", 4),  // 256 MiB declared
      unchecked_bytes,
      header_bytes,
  };
  const std::string file = path("garbage.ffrec");
  for (std::size_t g = 0; g < garbage.size(); ++g) {
    SCOPED_TRACE("garbage #" + std::to_string(g));
    write_bytes(file, bytes + garbage[g]);
    const auto r = read_expecting(file, 31);  // 30 and STOP
    EXPECT_EQ(r->stop_reason(), ReadStop::kCorrupt) << r->stop_detail();
    EXPECT_EQ(r->stop_offset(), offsets.back());
    EXPECT_NE(r->stop_detail().find("at byte " + std::to_string(offsets.back())), std::string::npos)
        << r->stop_detail();
  }
}

// A recording from before per-controller diagnostics: no names in the header,
// backstepping's six signals in each step's fixed `diagnostics` message. It
// reads into the generic form, named as the trace columns always were.
TEST_F(Recordings, OldFixedDiagnosticsReadAsNamedValues) {
  RecordingHeader h = header();
  h.diagnostic_names.clear();
  h.diagnostic_units.clear();
  record::Record head;
  record_codec::to_proto(h, *head.mutable_header());
  std::string bytes;
  record_codec::append_record(head, bytes);
  record::Record old_step;
  record::SlaveStep& s = *old_step.mutable_slave_step();
  s.set_stamp_ns(5);
  record::LegacyDiagnostics& d = *s.mutable_diagnostics();
  d.set_s(1.0);
  d.set_z(2.0);
  d.set_alpha_n(3.0);
  d.set_p_hat(4.0);
  d.set_w_eps_norm(5.0);
  d.set_w_alpha_norm(6.0);
  record_codec::append_record(old_step, bytes);
  const std::string file = path("old.ffrec");
  write_bytes(file, bytes);

  const Recording r = read_recording(file);
  ASSERT_EQ(r.slave_steps.size(), 1u);
  const std::vector<std::string> names = {"s_mps", "z_n",        "alpha_n",
                                          "p_hat", "w_eps_norm", "w_alpha_norm"};
  EXPECT_EQ(r.header.diagnostic_names, names);
  const std::span<const double> v = r.slave_steps[0].diagnostics.view();
  EXPECT_EQ(std::vector<double>(v.begin(), v.end()),
            (std::vector<double>{1.0, 2.0, 3.0, 4.0, 5.0, 6.0}));
}

TEST_F(Recordings, FilesThatAreNotRecordingsAreRefusedWithTheirReason) {
  const auto open_error = [](const std::string& file) -> std::string {
    try {
      RecordingReader r(file);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "(opened)";
  };
  EXPECT_NE(open_error(path("missing.ffrec")).find("No such file"), std::string::npos);

  write_bytes(path("empty.ffrec"), "");
  EXPECT_NE(open_error(path("empty.ffrec")).find("empty file"), std::string::npos);

  write_bytes(path("text.ffrec"), "t_s,x_m,xdot_mps\n0,0,0\n0.001,0,0\n");
  const std::string text_error = open_error(path("text.ffrec"));
  EXPECT_NE(text_error.find("not an ffteleop recording"), std::string::npos) << text_error;
  EXPECT_NE(text_error.find(path("text.ffrec")), std::string::npos) << text_error;

  const auto write_header = [&](const std::string& file, const std::string& magic,
                                std::uint32_t version) {
    record::Record r;
    record_codec::to_proto(header(), *r.mutable_header());
    r.mutable_header()->set_magic(magic);
    r.mutable_header()->set_format_version(version);
    std::string bytes;
    record_codec::append_record(r, bytes);
    write_bytes(file, bytes);
  };
  write_header(path("magic.ffrec"), "something-else", kRecordingFormatVersion);
  EXPECT_NE(open_error(path("magic.ffrec")).find("magic"), std::string::npos);
  write_header(path("v2.ffrec"), std::string(kRecordingMagic), 2);
  EXPECT_NE(open_error(path("v2.ffrec")).find("format version 2"), std::string::npos);

  record::Record not_header;
  not_header.mutable_event()->set_detail("first");
  std::string bytes;
  record_codec::append_record(not_header, bytes);
  write_bytes(path("event-first.ffrec"), bytes);
  EXPECT_NE(open_error(path("event-first.ffrec")).find("first record is not a header"),
            std::string::npos);
}

TEST_F(Recordings, WriterErrorsNameThePathAndTheReason) {
  const std::string missing_dir = path("no/such/dir/run.ffrec");
  try {
    RecordingWriter w(missing_dir, header());
    FAIL() << "created " << missing_dir;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing_dir), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos);
  }
  if (fs::exists("/dev/full")) {
    // An existing file is refused before anything is written; with overwrite,
    // the header's write fails (ENOSPC), and /dev/full stays in place.
    try {
      RecordingWriter w("/dev/full", header());
      FAIL() << "opened /dev/full without overwrite";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
    }
    RecordingWriterOptions overwrite;
    overwrite.overwrite = true;
    try {
      RecordingWriter w("/dev/full", header(), overwrite);
      FAIL() << "wrote a header to /dev/full";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos)
          << e.what();
    }
    EXPECT_TRUE(fs::exists("/dev/full"));
  }
}

// ---------------------------------------------------------------- no overwrite

TEST_F(Recordings, AnExistingFileIsRefusedAndLeftAsItIs) {
  write_sync(path(), 3);
  const std::string before = read_bytes(path());
  try {
    RecordingWriter w(path(), header());
    FAIL() << "overwrote " << path();
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path()), std::string::npos) << what;
    EXPECT_NE(what.find("already exists"), std::string::npos) << what;
    EXPECT_NE(what.find("--overwrite"), std::string::npos) << "says how to allow it: " << what;
  }
  EXPECT_EQ(read_bytes(path()), before);
  // Asked explicitly, the writer replaces it.
  RecordingWriterOptions options;
  options.overwrite = true;
  {
    RecordingWriter w(path(), header(), options);
    ASSERT_TRUE(w.event(7, EventKind::kInfo, 7.0, "second"));
    w.close();
  }
  const Recording rec = read_recording(path());
  EXPECT_EQ(rec.stop, ReadStop::kEndOfFile) << rec.stop_detail;
  ASSERT_EQ(rec.events.size(), 2u);  // INFO + STOP: nothing of the first recording
  EXPECT_EQ(rec.events[0].detail, "second");
}

TEST_F(Recordings, SymbolicLinksAreNeverFollowed) {
  const std::string target = path("target.txt");
  write_bytes(target, "precious");
  fs::create_symlink(target, path("link.ffrec"));
  fs::create_symlink(path("nowhere.txt"), path("dangling.ffrec"));
  RecordingWriterOptions overwrite;
  overwrite.overwrite = true;
  for (const bool allow : {false, true}) {
    for (const char* name : {"link.ffrec", "dangling.ffrec"}) {
      try {
        RecordingWriter w(path(name), header(), allow ? overwrite : RecordingWriterOptions{});
        FAIL() << "wrote through " << name << (allow ? " with overwrite" : "");
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_EQ(read_bytes(target), "precious");
  EXPECT_FALSE(fs::exists(path("nowhere.txt"))) << "created the dangling link's target";
  EXPECT_TRUE(fs::is_symlink(path("link.ffrec")));
}

// ---------------------------------------------------------------- write failures

// The descriptor this process holds open on `file`, or -1.
int descriptor_of(const std::string& file) {
  const fs::path wanted = fs::canonical(file);
  for (const auto& entry : fs::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const fs::path target = fs::read_symlink(entry.path(), ec);
    if (!ec && target == wanted) return std::stoi(entry.path().filename().string());
  }
  return -1;
}

// The disk fills up in the middle of a run: the writer's descriptor is
// replaced by /dev/full (every write: ENOSPC).
TEST_F(Recordings, AWriteFailureIsVisibleToTheLoopOnStderrAndAtClose) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  RecordingWriterOptions options;
  options.drain_period = milliseconds(1);
  RecordingWriter w(path(), header(), options);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(w.event(k, EventKind::kInfo, k, "before"));
  w.flush();
  EXPECT_FALSE(w.failed());
  EXPECT_TRUE(w.error().empty());
  const int fd = descriptor_of(path());
  ASSERT_GE(fd, 0);
  const int full = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  ASSERT_GE(full, 0);
  ASSERT_EQ(::dup2(full, fd), fd);
  ::close(full);

  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(w.event(10, EventKind::kInfo, 10, "lost"));  // in the ring: not yet written
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  while (!w.failed() && Clock::now() < give_up) std::this_thread::sleep_for(milliseconds(1));
  // The writer thread has printed its line by now: it prints before the
  // drain ends, and flush() waits for the drain.
  EXPECT_THROW(w.flush(), std::runtime_error);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(w.failed()) << "the loop is never told";
  EXPECT_EQ(w.error_number(), ENOSPC);
  EXPECT_NE(std::string(w.error()).find("No space left on device"), std::string::npos) << w.error();
  EXPECT_NE(err.find(path()), std::string::npos) << "stderr: " << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << "stderr: " << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one line: " << err;
  EXPECT_FALSE(w.event(11, EventKind::kInfo, 11, "after")) << "a push after the failure";
  EXPECT_EQ(w.dropped(), 0u) << "a failure is not a full ring";
  try {
    w.close();
    FAIL() << "close() hid the failure";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos);
  }
  // The file keeps everything written before the failure, and no STOP.
  const Recording rec = read_recording(path());
  EXPECT_EQ(rec.stop, ReadStop::kEndOfFile) << rec.stop_detail;
  ASSERT_EQ(rec.events.size(), 10u);
  EXPECT_EQ(rec.events.back().detail, "before");
}

// A file size limit (RLIMIT_FSIZE, SIGXFSZ ignored: EFBIG) cuts a write in
// the middle of a record. The recording then ends at the last complete
// record, followed by Event WRITER_FAILED.
TEST_F(Recordings, AWriteCutInARecordEndsWithTheLastCompleteOneAndWriterFailed) {
  const std::string file = path();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int code = 10;
    try {
      ::signal(SIGXFSZ, SIG_IGN);
      RecordingWriter w(file, header());
      const std::string detail(100, 'x');  // every INFO record the same size
      w.event(1, EventKind::kInfo, 0.0, detail);
      w.flush();
      const auto header_and_one = fs::file_size(file);
      w.event(1, EventKind::kInfo, 1.0, detail);
      w.flush();
      const auto record = fs::file_size(file) - header_and_one;
      // Room for 3 more records and all but one byte of a 4th.
      const rlimit limit{fs::file_size(file) + 4 * record - 1, RLIM_INFINITY};
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(11);
      for (int k = 2; k < 8; ++k) w.event(1, EventKind::kInfo, k, detail);  // one drain
      try {
        w.flush();
        code = 12;  // the limit did not bite
      } catch (const std::runtime_error&) {
        code = w.error_number() == EFBIG ? 0 : 13;
      }
      try {
        w.close();
        code = 14;
      } catch (const std::runtime_error&) {
      }
    } catch (...) {
      code = 15;
    }
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  ASSERT_EQ(WEXITSTATUS(status), 0) << "10 ctor, 11 setrlimit, 12 no failure, 13 errno, 14 close";

  const Recording rec = read_recording(file);
  EXPECT_EQ(rec.stop, ReadStop::kEndOfFile) << "a cut record is left: " << rec.stop_detail;
  ASSERT_EQ(rec.events.size(), 6u) << "2 before the limit, 3 within it, WRITER_FAILED";
  for (int k = 0; k < 5; ++k) EXPECT_EQ(rec.events[k].value, k);
  const EventEntry& last = rec.events.back();
  EXPECT_EQ(last.kind, EventKind::kWriterFailed);
  EXPECT_EQ(last.value, EFBIG);
  EXPECT_NE(last.detail.find("File too large"), std::string::npos) << last.detail;
  EXPECT_EQ(event_kind_name(last.kind), "writer_failed");
}

TEST_F(Recordings, AFullRingCountsDropsInsteadOfBlocking) {
  RecordingWriterOptions options;
  options.ring_capacity = 16;
  options.drain_period = milliseconds(10'000);  // nothing drains while we push
  std::uint64_t accepted = 0;
  {
    RecordingWriter w(path(), header(), options);
    for (int k = 0; k < 1000; ++k) accepted += w.event(k, EventKind::kInfo, k) ? 1 : 0;
    EXPECT_EQ(accepted, 16u);
    EXPECT_EQ(w.dropped(), 1000u - accepted);
    w.close();
  }
  const Recording rec = read_recording(path());
  ASSERT_EQ(rec.events.size(), accepted + 2);  // + WRITER_DROPPED + STOP
  for (std::uint64_t k = 0; k < accepted; ++k) EXPECT_EQ(rec.events[k].value, k);
  EXPECT_EQ(rec.events[accepted].kind, EventKind::kWriterDropped);
  EXPECT_EQ(rec.events[accepted].value, 1000.0 - accepted);
  EXPECT_EQ(rec.events.back().kind, EventKind::kStop);
  EXPECT_EQ(rec.events.back().value, 1000.0 - accepted);
}

// The control loop and DDS listener threads may record at the same time.
TEST_F(Recordings, SeveralThreadsMayPushAtOnce) {
  constexpr int kThreads = 4;
  constexpr int kEach = 3000;
  RecordingWriterOptions options;
  options.drain_period = milliseconds(1);  // drain while they push
  {
    RecordingWriter w(path(), header(), options);
    std::vector<std::thread> producers;
    for (int t = 0; t < kThreads; ++t) {
      producers.emplace_back([&w, t] {
        for (int k = 0; k < kEach; ++k) {
          while (!w.event(t, EventKind::kInfo, k)) std::this_thread::yield();
        }
      });
    }
    for (std::thread& p : producers) p.join();
    w.close();
  }
  const Recording rec = read_recording(path());
  std::vector<int> next(kThreads, 0);
  for (const EventEntry& e : rec.events) {
    if (e.kind != EventKind::kInfo) continue;
    const auto t = static_cast<std::size_t>(e.stamp_ns);
    ASSERT_LT(t, next.size());
    EXPECT_EQ(e.value, next[t]++) << "thread " << t << "'s events out of order";
  }
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(next[t], kEach) << "thread " << t;
}

TEST_F(Recordings, EventDetailIsCutAtACharacterAndKeptValidUtf8) {
  std::string euros;
  for (int k = 0; k < 100; ++k) euros += "\xe2\x82\xac";  // €, 3 bytes
  {
    RecordingWriter w(path(), header());
    ASSERT_TRUE(w.event(1, EventKind::kInfo, 0, euros));
    ASSERT_TRUE(w.event(2, EventKind::kInfo, 0, "bad \xff byte"));
    w.close();
  }
  const Recording rec = read_recording(path());
  ASSERT_EQ(rec.events.size(), 3u);
  EXPECT_EQ(rec.events[0].detail, euros.substr(0, 42 * 3));  // 126 of 128 bytes
  EXPECT_EQ(rec.events[1].detail, "bad \xef\xbf\xbd byte");
}

// A child process records events (stamped when pushed, one per millisecond)
// until the parent kills it with SIGKILL; everything pushed at least 150 ms
// before the kill must be in the file.
TEST_F(Recordings, AKilledWriterLosesNothingPushed150msBeforeTheKill) {
  const std::string file = path();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      RecordingWriter w(file, header());
      const auto give_up = Clock::now() + std::chrono::seconds(20);  // never outlive the test
      for (int k = 0; Clock::now() < give_up; ++k) {
        w.event(realtime_now_ns(), EventKind::kInfo, k, "alive");
        if (k % 4 == 0) w.slave_step(step(k));
        std::this_thread::sleep_for(milliseconds(1));
      }
    } catch (...) {
    }
    _exit(0);
  }
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      if (pid <= 0) return;
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  } reaper{child};

  // Wait (bounded) for the child's header, then let it record for a while.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (!(fs::exists(file) && fs::file_size(file) > 0) && Clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_TRUE(fs::exists(file) && fs::file_size(file) > 0) << "the child never wrote its header";
  std::this_thread::sleep_for(milliseconds(400));
  const std::int64_t kill_ns = realtime_now_ns();
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  reaper.pid = 0;  // reaped already
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  const Recording rec = read_recording(file);
  EXPECT_TRUE(rec.stop == ReadStop::kEndOfFile || rec.stop == ReadStop::kTruncated)
      << rec.stop_detail;
  ASSERT_FALSE(rec.events.empty());
  for (std::size_t k = 0; k < rec.events.size(); ++k) {
    ASSERT_EQ(rec.events[k].value, static_cast<double>(k)) << "a gap in the recorded events";
  }
  EXPECT_NE(rec.events.back().kind, EventKind::kStop);
  // Events are pushed in stamp order and the file holds a gap-free prefix of
  // them, so if the last one kept was pushed within 150 ms of the kill, every
  // one pushed earlier than that is kept too.
  EXPECT_GE(rec.events.back().stamp_ns, kill_ns - 150'000'000)
      << "the last " << (kill_ns - rec.events.back().stamp_ns) / 1'000'000
      << " ms before the kill are missing";
}

}  // namespace
}  // namespace ffteleop
