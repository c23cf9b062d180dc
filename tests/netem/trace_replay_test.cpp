#include "netem/engine/trace_replay.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "netem/engine/impairment_engine.hpp"
#include "netem/engine/spec_parser.hpp"

namespace ffteleop::netem {
namespace {

constexpr std::int64_t kMs = 1'000'000;

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string error_of(const std::string& csv, const std::string& name = "t.csv") {
  try {
    parse_trace(csv, name);
  } catch (const TraceError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TraceReplay, ParsesDelaysAndLosses) {
  const Trace t = parse_trace(
      "# recorded on the lab link\n"
      "seq,delay_ms,lost\r\n"
      "1,100.5,0\r\n"
      "\n"
      "2, 99 ,false\n"
      "3,,1\n"
      "4,0,true",
      "t.csv");
  EXPECT_EQ(t.name, "t.csv");
  const std::vector<TraceSample> expected = {
      {100'500'000, false}, {99'000'000, false}, {0, true}, {0, true}};
  EXPECT_EQ(t.samples, expected);
  EXPECT_EQ(parse_trace("delay_us\n250\n", "u").samples,
            (std::vector<TraceSample>{{250'000, false}}));
  EXPECT_EQ(parse_trace("lost,delay_ns\n0,7\n", "n").samples,
            (std::vector<TraceSample>{{7, false}}));
}

TEST(TraceReplay, EngineReproducesTheFileAndStartsAgainAfterTheEnd) {
  const std::string path =
      write_file("netem_trace_ok.csv", "delay_ms,lost\n100,0\n120.25,0\n0,1\n80,0\n");
  ImpairmentSpec spec = parse_spec("trace " + path);
  load_traces(spec);
  ImpairmentEngine engine(spec);
  const std::vector<std::int64_t> delays = {100 * kMs, 120'250'000, -1, 80 * kMs};
  for (int i = 0; i < 12; ++i) {
    const std::int64_t now = i * kMs;
    const Decision d = engine.decide(now, 100);
    const std::int64_t expected = delays[static_cast<std::size_t>(i % 4)];
    if (expected < 0) {
      ASSERT_TRUE(d.drop) << i;
    } else {
      ASSERT_FALSE(d.drop) << i;
      ASSERT_EQ(d.release_ns[0], now + expected) << i;
    }
  }
}

TEST(TraceReplay, CombinesWithDuplicateAndFifo) {
  ImpairmentSpec spec = parse_spec("trace mem.csv duplicate 100% reorder-policy fifo");
  spec.trace->data = std::make_shared<const Trace>(parse_trace("delay_ms\n50\n10\n", "mem.csv"));
  ImpairmentEngine engine(spec);
  const Decision a = engine.decide(0, 100);
  const Decision b = engine.decide(kMs, 100);
  EXPECT_EQ(a.copies, 2);
  EXPECT_EQ(a.release_ns[0], 50 * kMs);
  EXPECT_EQ(b.release_ns[0], 50 * kMs);  // its own 11 ms, held behind the first
}

TEST(TraceReplay, ScheduleLoadsEachFileOnce) {
  const std::string path = write_file("netem_trace_shared.csv", "delay_ms\n5\n");
  Schedule s = parse_schedule("0s trace " + path + "; 1s delay 1ms; 2s trace " + path);
  load_traces(s);
  ASSERT_TRUE(s.steps[0].spec.trace->data);
  EXPECT_EQ(s.steps[0].spec.trace->data, s.steps[2].spec.trace->data);
  ImpairmentEngine engine(s);
  EXPECT_EQ(engine.decide(0, 100).release_ns[0], 5 * kMs);
}

TEST(TraceReplay, BadFilesNameTheFileAndLine) {
  const std::string missing = ::testing::TempDir() + "netem_no_such_trace.csv";
  try {
    load_trace(missing);
    FAIL() << "no error";
  } catch (const TraceError& e) {
    EXPECT_EQ(std::string(e.what()),
              "netem trace " + missing + ": cannot open: No such file or directory");
  }
  const std::string empty = write_file("netem_trace_empty.csv", "");
  try {
    load_trace(empty);
    FAIL() << "no error";
  } catch (const TraceError& e) {
    EXPECT_EQ(std::string(e.what()),
              "netem trace " + empty +
                  ": no samples: expected a header (delay_ms,lost) and at least one row");
  }
  EXPECT_EQ(error_of("delay_ms,lost\n"),
            "netem trace t.csv: no samples: expected a header (delay_ms,lost) and at least one "
            "row");
  EXPECT_EQ(error_of("delay_ms,lost\n100,0\nabc,0\n"),
            "netem trace t.csv:3: delay_ms = abc: expected a number");
  EXPECT_EQ(error_of("# header next\ndelay_ms,lost\n100,0\n\n-1,0\n"),
            "netem trace t.csv:5: delay_ms = -1: must be >= 0");
  EXPECT_EQ(error_of("delay_ms,lost\n100,maybe\n"),
            "netem trace t.csv:2: lost = maybe: expected 0 or 1");
  EXPECT_EQ(error_of("delay_ms,lost\n100\n"),
            "netem trace t.csv:2: expected 2 fields as in the header, found 1");
  EXPECT_EQ(error_of("delay_ms,lost\n,0\n"), "netem trace t.csv:2: delay_ms = : expected a number");
  EXPECT_EQ(error_of("latency,lost\n1,0\n"),
            "netem trace t.csv:1: expected a header naming a delay column (delay_ms, delay_us or "
            "delay_ns) and optionally lost, as in delay_ms,lost; found 'latency,lost'");
  EXPECT_EQ(error_of("delay_ms,delay_us\n1,2\n"),
            "netem trace t.csv:1: expected one delay column, found delay_ms and delay_us");
}

// A FIFO or a device is refused at once: never waited on, never read whole.
TEST(TraceReplay, RefusesFilesThatAreNotRegular) {
  const std::string fifo = ::testing::TempDir() + "netem_trace_fifo.csv";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {fifo, "a FIFO"}, {"/dev/zero", "a character device"}, {"/", "a directory"}};
  for (const auto& [path, kind] : cases) {
    try {
      load_trace(path);
      ADD_FAILURE() << path << ": no error";
    } catch (const TraceError& e) {
      EXPECT_EQ(std::string(e.what()),
                "netem trace " + path + ": not a regular file (" + kind + ")");
    }
  }
  ::unlink(fifo.c_str());
}

TEST(TraceReplay, RefusesAFileOverTheSizeLimitNamingItAndTheLimit) {
  EXPECT_EQ(kMaxTraceBytes, std::size_t{16} << 20);
  const std::string big = ::testing::TempDir() + "netem_trace_big.csv";
  {
    std::ofstream out(big, std::ios::binary);
    out << "delay_ms,lost\n";
  }
  // Sparse: the size without the disk space.
  ASSERT_EQ(::truncate(big.c_str(), static_cast<off_t>(kMaxTraceBytes) + 1), 0);
  try {
    load_trace(big);
    ADD_FAILURE() << "no error";
  } catch (const TraceError& e) {
    EXPECT_EQ(std::string(e.what()), "netem trace " + big +
                                         ": larger than 16 MiB (16777216 bytes), the limit for "
                                         "a trace");
  }
  // At the limit exactly, it is read (and then parsed: here, all but the header is NULs).
  ASSERT_EQ(::truncate(big.c_str(), static_cast<off_t>(kMaxTraceBytes)), 0);
  try {
    load_trace(big);
    ADD_FAILURE() << "no error";
  } catch (const TraceError& e) {
    EXPECT_EQ(std::string(e.what()).find("larger than"), std::string::npos) << e.what();
  }
  ::unlink(big.c_str());
}

}  // namespace
}  // namespace ffteleop::netem
