// Bad files (issue #7, item 3), for every file ffteleop reads: scenario
// configs, experiments, netem configs, netem traces and recordings. Each of
// empty, huge, binary garbage, a PNG, another kind's valid file, and a
// valid file cut short gives that loader's own error, naming the file, and
// never a crash or another exception. The files that are valid for two
// loaders (an empty text config) are named in the table.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "common/edge/record/recording_writer.hpp"
#include "lab/sweep/experiment.hpp"
#include "netem/engine/schedule.hpp"
#include "netem/engine/spec_error.hpp"
#include "netem/engine/trace_replay.hpp"
#include "netem/relay/relay_config.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

enum class Outcome { kLoads, kRefused };

struct Loader {
  const char* name;
  std::function<void(const std::string&)> load;
  // Whether a refusal is this loader's documented error type.
  std::function<bool(const std::exception&)> own_error;
};

class BadFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ffteleop-bad-files-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  // A small valid recording (header, a few records, closed).
  std::string valid_recording() {
    const std::string path = (dir_ / "valid.rec").string();
    RecordingHeader header;
    header.role = "slave";
    header.controller = "tuning";
    header.scenario_text = to_text(preset_scenario("paper"));
    {
      RecordingWriter writer(path, header);
      for (std::uint64_t k = 1; k <= 50; ++k) {
        ForceCommand c;
        c.seq = k;
        c.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
        writer.command_sent(c, c.stamp_ns);
      }
      writer.close();
    }
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }

  fs::path dir_;
};

bool is_config_error(const std::exception& e) {
  return dynamic_cast<const ConfigError*>(&e) != nullptr;
}

TEST_F(BadFiles, EveryLoaderRefusesWhatIsNotItsFileWithItsOwnErrorNamingTheFile) {
  const std::string recording = valid_recording();
  const std::string scenario = to_text(preset_scenario("paper"));
  const std::string png = std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16) + std::string(64, '\0');
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 7919 + 13) % 256);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"empty", ""},
      {"huge", std::string(2 << 20, 'a')},
      {"garbage", garbage},
      {"png", png},
      {"recording", recording},
      {"recording-header-cut", recording.substr(0, 40)},
      {"recording-cut", recording.substr(0, recording.size() - 10)},
      {"scenario", scenario},
      {"scenario-cut", scenario.substr(0, scenario.size() / 2 + 7)},
      {"trace", "delay_us,lost\n100,0\n120,1\n"},
  };
  const std::vector<Loader> loaders = {
      {"scenario", [](const std::string& p) { load_scenario_file(p, preset_scenario("paper")); },
       is_config_error},
      {"experiment", [](const std::string& p) { load_experiment(p); }, is_config_error},
      {"netem config", [](const std::string& p) { netem::load_relay_config(p); }, is_config_error},
      {"netem trace", [](const std::string& p) { netem::load_trace(p); },
       [](const std::exception& e) { return dynamic_cast<const netem::TraceError*>(&e); }},
      {"recording",
       [](const std::string& p) {
         RecordingReader reader(p);
         while (reader.next()) {
         }
       },
       [](const std::exception& e) { return dynamic_cast<const std::runtime_error*>(&e); }},
  };
  // What does load: each loader's own valid file, and an empty text config
  // (a config states only what it changes).
  auto expected = [](const std::string& loader, const std::string& file) {
    if (loader == "scenario") return file == "scenario" || file == "empty";
    if (loader == "experiment" || loader == "netem config") return file == "empty";
    if (loader == "netem trace") return file == "trace";
    return file == "recording" || file == "recording-cut";  // cut: read up to the cut
  };
  for (const auto& [file, bytes] : files) {
    const std::string path = write(file, bytes);
    for (const Loader& loader : loaders) {
      SCOPED_TRACE(std::string(loader.name) + " given " + file);
      const Outcome want = expected(loader.name, file) ? Outcome::kLoads : Outcome::kRefused;
      try {
        loader.load(path);
        EXPECT_EQ(want, Outcome::kLoads) << "accepted";
      } catch (const std::exception& e) {
        EXPECT_EQ(want, Outcome::kRefused) << "refused: " << e.what();
        EXPECT_TRUE(loader.own_error(e)) << "another exception type: " << e.what();
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos)
            << "the message does not name the file: " << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos)
            << "not one line: " << e.what();
      }
    }
  }
}

TEST_F(BadFiles, ACutRecordingKeepsEveryCompleteRecordAndSaysWhereItStopped) {
  const std::string bytes = valid_recording();
  const std::string whole = write("whole.rec", bytes);
  RecordingReader full(whole);
  const std::size_t header_end = full.offset();
  std::uint64_t all = 0;
  while (full.next()) ++all;
  ASSERT_GT(all, 40u);
  const std::size_t body = bytes.size() - header_end;
  for (std::size_t cut : {bytes.size() - 1, header_end + body / 2, header_end + body / 3}) {
    SCOPED_TRACE(cut);
    const std::string path = write("cut.rec", bytes.substr(0, cut));
    RecordingReader reader(path);
    std::uint64_t records = 0;
    while (reader.next()) ++records;
    EXPECT_LE(records, all);
    EXPECT_GT(records, 0u);
    EXPECT_NE(reader.stop_reason(), ReadStop::kNone);
    EXPECT_LE(reader.stop_offset(), cut) << "stopped inside the file";
    EXPECT_FALSE(reader.stop_detail().empty());
  }
}

// netem specs as they come from a command line or a config: huge, binary,
// overflowing, out of range. Each gives a SpecError of one short line, or
// parses where it is right to.
TEST(BadNetemSpecs, EachGivesOneShortSpecErrorOrParses) {
  std::string many_steps;
  for (int i = 0; i < 20000; ++i) many_steps += std::to_string(i) + "s delay 1ms; ";
  const std::vector<std::pair<std::string, bool>> specs = {
      // spec, parses
      {"", true},
      {std::string(1 << 20, 'x'), false},
      {std::string("delay 100ms\0loss 5%", 20), false},
      {"\xff\xfe\x80 delay", false},
      {"delay " + std::string(400, '9') + "ms", false},
      {"delay 1e999ms", false},
      {"delay -5ms", false},
      {"delay nanms", false},
      {"delay infms", false},
      {"loss 200%", false},
      {"loss -1%", false},
      {"rate 0bit", false},
      {"delay 100ms 10ms distribution /etc/passwd", false},
      {many_steps, true},
      {many_steps + "oops", false},
  };
  for (const auto& [spec, parses] : specs) {
    SCOPED_TRACE(spec.substr(0, 60));
    try {
      netem::parse_impairment(spec);
      EXPECT_TRUE(parses) << "accepted";
    } catch (const netem::SpecError& e) {
      EXPECT_FALSE(parses) << "refused: " << e.what();
      const std::string message = e.what();
      EXPECT_LT(message.size(), 300u) << message.substr(0, 400);
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

// A long trace with one bad row: the error names the file and that row's line.
TEST_F(BadFiles, ATraceWithOneBadRowAmongManyNamesItsLine) {
  std::string trace = "delay_us,lost\n";
  for (int i = 0; i < 100000; ++i) trace += std::to_string(100 + i % 50) + ",0\n";
  const std::string good = write("long.csv", trace);
  EXPECT_EQ(netem::load_trace(good).samples.size(), 100000u);
  const std::string bad = write("bad-row.csv", trace + "12x,0\n" + "100,0\n");
  try {
    netem::load_trace(bad);
    ADD_FAILURE() << "accepted";
  } catch (const netem::TraceError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ":100002"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ffteleop
