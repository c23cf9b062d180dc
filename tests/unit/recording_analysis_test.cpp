#include "lab/analysis/recording_analysis.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "common/edge/record/recording_writer.hpp"
#include "lab/analysis/metrics_json.hpp"
#include "lab/analysis/trace_csv.hpp"
#include "lab/commands/report_command.hpp"
#include "lab/report/figures.hpp"
#include "lab/report/html_report.hpp"
#include "lab/report/recording_report.hpp"
#include "lab/report/report.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;  // the master's command seq 1
constexpr std::int64_t kMs = 1'000'000;

Recording recording(const std::string& role, const Scenario& scenario) {
  Recording r;
  r.path = role + ".ffrec";
  r.header.role = role;
  r.header.controller = "tuning";
  r.header.scenario_text = to_text(scenario);
  r.header.loop_period_ns = kMs;
  r.stop = ReadStop::kEndOfFile;
  return r;
}

void close_like_the_writer(Recording& r) {
  r.events.push_back({0, EventKind::kStop, 0.0, "recording closed"});
}

ForceCommand command(std::uint64_t seq) {
  ForceCommand c;
  c.seq = seq;
  c.stamp_ns = kT0 + static_cast<std::int64_t>(seq - 1) * kMs;
  c.force_n = 1e-3 * static_cast<double>(seq);
  return c;
}

// A synthetic run with known link delays: 1000 commands, forward delay
// 100 + (seq mod 10) ms; 1000 states, backward delay 50 + (seq mod 4) ms,
// each echoing the command of its seq and sent 0.5 ms after it; slave steps
// every ms from 20 ms before t = 0 to 20 ms after the 0.5 s scenario ends,
// in SAFE_HOLD from 100 to 150 ms.
struct SyntheticRun {
  Scenario scenario;
  Recording master;
  Recording slave;

  SyntheticRun() {
    scenario.simulation.duration_s = 0.5;
    master = recording("master", scenario);
    slave = recording("slave", scenario);
    for (std::uint64_t seq = 1; seq <= 1000; ++seq) {
      const ForceCommand c = command(seq);
      master.commands_sent.push_back({c, c.stamp_ns});
      const std::int64_t forward = (100 + static_cast<std::int64_t>(seq % 10)) * kMs;
      const bool accepted = seq % 100 != 0;
      slave.commands_received.push_back(
          {c, c.stamp_ns, c.stamp_ns + forward, accepted,
           accepted ? RejectReason::kNone : RejectReason::kOldOrDuplicateSeq});

      SlaveState s;
      s.seq = seq;
      s.stamp_ns = c.stamp_ns + kMs / 2;
      s.command_seq = seq;
      s.command_stamp_ns = c.stamp_ns;
      const std::int64_t backward = (50 + static_cast<std::int64_t>(seq % 4)) * kMs;
      master.states_received.push_back({s, s.stamp_ns, s.stamp_ns + backward, true});
    }
    for (int k = -20; k <= 520; ++k) {
      SlaveStepEntry e;
      e.stamp_ns = kT0 + k * kMs;
      e.out.position_m = k;  // tells the rows apart
      e.status = (k < 0 || (k >= 100 && k < 150)) ? SlaveStatus::kSafeHold : SlaveStatus::kActive;
      slave.slave_steps.push_back(e);
    }
    slave.events.push_back({kT0 + 100 * kMs, EventKind::kDeadlineMissed, 1, ""});
    slave.events.push_back({kT0 + 101 * kMs, EventKind::kDeadlineMissed, 2, ""});
    slave.events.push_back({kT0 + 101 * kMs, EventKind::kStatusChanged, 1, "safe hold"});
    slave.events.push_back({kT0 + 150 * kMs, EventKind::kStatusChanged, 0, "active"});
    close_like_the_writer(master);
    close_like_the_writer(slave);
  }
};

TEST(DelayStats, NearestRankPercentilesAreMeasuredValues) {
  const DelayStats d = delay_stats({5, 1, 4, 2, 3});
  EXPECT_EQ(d.count, 5u);
  EXPECT_EQ(d.mean_ms, 3.0);
  EXPECT_EQ(d.p50_ms, 3.0);  // rank ⌈2.5⌉ = 3
  EXPECT_EQ(d.p90_ms, 5.0);  // rank ⌈4.5⌉ = 5
  EXPECT_EQ(d.p99_ms, 5.0);
  EXPECT_EQ(d.max_ms, 5.0);
  const DelayStats one = delay_stats({7});
  EXPECT_EQ(one.p50_ms, 7.0);
  EXPECT_EQ(one.p99_ms, 7.0);
  const DelayStats none = delay_stats({});
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.max_ms, 0.0);
}

TEST(RecordingAnalysis, MeasuresTheKnownDelaysExactly) {
  const SyntheticRun run;
  const RunAnalysis a = analyze_run({&run.master, &run.slave});

  // 100..109 ms, 100 samples each: the 500th is 104, the 900th 108, the 990th 109.
  ASSERT_TRUE(a.forward_delay);
  EXPECT_EQ(a.forward_delay->count, 1000u);
  EXPECT_EQ(a.forward_delay->mean_ms, 104.5);
  EXPECT_EQ(a.forward_delay->p50_ms, 104.0);
  EXPECT_EQ(a.forward_delay->p90_ms, 108.0);
  EXPECT_EQ(a.forward_delay->p99_ms, 109.0);
  EXPECT_EQ(a.forward_delay->max_ms, 109.0);

  // 50..53 ms, 250 samples each.
  ASSERT_TRUE(a.backward_delay);
  EXPECT_EQ(a.backward_delay->count, 1000u);
  EXPECT_EQ(a.backward_delay->mean_ms, 51.5);
  EXPECT_EQ(a.backward_delay->p50_ms, 51.0);
  EXPECT_EQ(a.backward_delay->p90_ms, 53.0);
  EXPECT_EQ(a.backward_delay->max_ms, 53.0);

  // The state leaves 0.5 ms after the command it echoes was sent.
  ASSERT_TRUE(a.round_trip);
  EXPECT_EQ(a.round_trip->count, 1000u);
  EXPECT_EQ(a.round_trip->p50_ms, 51.5);
  EXPECT_EQ(a.round_trip->p99_ms, 53.5);
  EXPECT_EQ(a.round_trip->max_ms, 53.5);

  ASSERT_TRUE(a.slave_side);
  EXPECT_EQ(a.slave_side->samples_received, 1000u);
  EXPECT_EQ(a.slave_side->rejected[static_cast<int>(RejectReason::kOldOrDuplicateSeq)], 10u);
  EXPECT_EQ(a.slave_side->events[static_cast<int>(EventKind::kDeadlineMissed)], 2u);
  EXPECT_EQ(a.slave_side->events[static_cast<int>(EventKind::kStatusChanged)], 2u);
  EXPECT_TRUE(a.slave_side->closed);
  // Steps 100..149 ms are in SAFE_HOLD, each until the next step; the 20 ms
  // before t = 0 are outside the trajectory.
  EXPECT_NEAR(a.slave_side->safe_hold_s, 0.050, 1e-12);
  EXPECT_EQ(a.slave_side->fault_s, 0.0);
  EXPECT_TRUE(a.warnings.empty()) << a.warnings.front();

  const std::string json = delays_to_json({a});
  EXPECT_NE(json.find("\"forward_delay_ms\": {\"count\": 1000, \"mean\": 104.5, \"p50\": 104, "
                      "\"p90\": 108, \"p99\": 109, \"max\": 109}"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"old_or_duplicate_seq\": 10"), std::string::npos) << json;
  EXPECT_NE(json.find("\"deadline_missed\": 2"), std::string::npos) << json;
}

TEST(RecordingAnalysis, DelaySamplesAreTheSamplesBehindTheStatistics) {
  SyntheticRun run;
  run.master.states_received[0].state.command_seq = 0;  // echoes no command: no round trip
  run.master.states_received[1].accepted = false;
  const std::vector<DelaySample> samples = delay_samples(&run.master, &run.slave);
  ASSERT_EQ(samples.size(), 1000u + 1000u + 999u);

  std::vector<double> forward, backward, round_trip;
  for (const DelaySample& d : samples) {
    (d.path == DelayPath::kForward    ? forward
     : d.path == DelayPath::kBackward ? backward
                                      : round_trip)
        .push_back(d.delay_ms);
  }
  EXPECT_EQ(forward, forward_delays_ms(run.slave));
  EXPECT_EQ(backward, backward_delays_ms(run.master));
  EXPECT_EQ(round_trip, round_trip_ms(run.master));

  // Forward first, in file order: command seq 1 took 101 ms; seq 100 was rejected.
  EXPECT_EQ(samples[0].path, DelayPath::kForward);
  EXPECT_EQ(samples[0].seq, 1u);
  EXPECT_EQ(samples[0].reception_stamp_ns, kT0 + 101 * kMs);
  EXPECT_EQ(samples[0].delay_ms, 101.0);
  EXPECT_TRUE(samples[0].accepted);
  EXPECT_FALSE(samples[99].accepted);
  // Then the states (seq 1: 51 ms back; seq 2 rejected), then the round trips.
  EXPECT_EQ(samples[1000].path, DelayPath::kBackward);
  EXPECT_EQ(samples[1000].delay_ms, 51.0);
  EXPECT_FALSE(samples[1001].accepted);
  EXPECT_EQ(samples[2000].path, DelayPath::kRoundTrip);
  EXPECT_EQ(samples[2000].seq, 2u);
  EXPECT_EQ(samples[2000].delay_ms, 52.5);

  EXPECT_TRUE(delay_samples(nullptr, nullptr).empty());
  EXPECT_EQ(delay_samples(nullptr, &run.slave).size(), 1000u);
  EXPECT_EQ(delay_samples(&run.master, nullptr).size(), 1999u);
}

TEST(RecordingAnalysis, DelaySamplesAsCsv) {
  const std::vector<DelaySample> samples = {
      {DelayPath::kForward, 1, kT0 + 100 * kMs + 1, 100.000001, true},
      {DelayPath::kBackward, 7, kT0 - kMs, 0.5, false},
      {DelayPath::kRoundTrip, 3, kT0, 200.25, true}};
  const TimeOrigin origin{kT0, "test"};
  EXPECT_EQ(delay_samples_csv(samples, origin),
            "path,seq,t_s,delay_ms,accepted\n"
            "forward,1,0.100000001,100.000001,1\n"
            "backward,7,-0.001000000,0.500000,0\n"
            "round_trip,3,0.000000000,200.250000,1\n");
  EXPECT_EQ(delay_samples_csv(samples, std::nullopt).substr(31, 27),
            "forward,1,,100.000001,1\nbac");
  EXPECT_EQ(delay_samples_csv({}, origin), "path,seq,t_s,delay_ms,accepted\n");
}

TEST(RecordingAnalysis, TheScenarioComesFromTheHeader) {
  Recording r = recording("slave", Scenario{});
  r.header.scenario_text = "simulation { duration_s: 0.5 }\nsection_of_a_newer_ffteleop { x: 1 }\n";
  const Scenario s = recording_scenario(r);
  EXPECT_EQ(s.simulation.duration_s, 0.5);
  EXPECT_EQ(s.name, "paper");  // the rest from the preset

  r.header.scenario_text = "simulation { duration_s: -1 }";
  EXPECT_THROW(recording_scenario(r), ConfigError);
  r.header.scenario_text = "simulation { duration_s: }";
  try {
    recording_scenario(r);
    FAIL() << "parsed a broken scenario";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("slave.ffrec: header scenario:1:"), std::string::npos)
        << e.what();
  }
}

// The controller name a slave recording stores is looked up in the registry;
// one this build does not register is an error naming the registered ones.
TEST(RecordingAnalysis, AnUnregisteredControllerInTheHeaderIsAClearError) {
  Recording slave = recording("slave", Scenario{});
  slave.header.controller = "pid";
  try {
    analyze_run({nullptr, &slave});
    FAIL() << "analysed a recording of an unknown controller";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(
        message.find("slave.ffrec: header controller: unknown controller 'pid' (registered: "),
        std::string::npos)
        << message;
    for (const std::string& name : controller_registry().names()) {
      EXPECT_NE(message.find(name), std::string::npos) << message;
    }
  }
}

TEST(RecordingAnalysis, RoundTripSkipsStatesThatEchoNoCommand) {
  Recording master = recording("master", Scenario{});
  SlaveState s;  // command_seq 0: nothing applied yet
  master.states_received.push_back({s, 0, 5 * kMs, true});
  EXPECT_TRUE(round_trip_ms(master).empty());
  EXPECT_EQ(backward_delays_ms(master), std::vector<double>{5.0});
}

TEST(RecordingAnalysis, TimeZeroIsTheMastersFirstCommand) {
  const SyntheticRun run;
  const auto origin = time_origin(&run.master, &run.slave, kMs);
  ASSERT_TRUE(origin);
  EXPECT_EQ(origin->stamp_ns, kT0);
  EXPECT_EQ(origin->source, "master's command seq 1");

  const std::vector<TraceRow> rows = slave_trace(run.slave, &run.master, *origin, 0.5);
  ASSERT_EQ(rows.size(), 501u);  // t = 0, 1 ms, ..., 0.5 s
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].slave.position_m, static_cast<double>(k));
    EXPECT_EQ(rows[k].t_s, static_cast<double>(static_cast<std::int64_t>(k) * kMs) * 1e-9);
    // What the master sent at that instant: command seq k + 1, sent at k ms.
    EXPECT_EQ(rows[k].operator_output.force_n, command(k + 1).force_n);
  }
}

TEST(RecordingAnalysis, WithoutAMasterTimeZeroComesFromTheSlavesFirstCommand) {
  SyntheticRun run;
  auto origin = time_origin(nullptr, &run.slave, kMs);
  ASSERT_TRUE(origin);
  EXPECT_EQ(origin->stamp_ns, kT0);
  const std::vector<TraceRow> rows = slave_trace(run.slave, nullptr, *origin, 0.5);
  ASSERT_EQ(rows.size(), 501u);
  EXPECT_EQ(rows.front().slave.position_m, 0.0);
  EXPECT_TRUE(std::isnan(rows.front().operator_output.force_n));

  // Commands 1-3 lost on the way: seq 4's stamp, three periods back.
  run.slave.commands_received.erase(run.slave.commands_received.begin(),
                                    run.slave.commands_received.begin() + 3);
  origin = time_origin(nullptr, &run.slave, kMs);
  ASSERT_TRUE(origin);
  EXPECT_EQ(origin->stamp_ns, kT0);
  EXPECT_EQ(origin->source, "slave's received command seq 4 minus 3 periods");

  run.slave.commands_received.clear();
  EXPECT_FALSE(time_origin(nullptr, &run.slave, kMs));
}

TEST(RecordingAnalysis, PairsEachSlaveWithTheMasterThatSentItsCommands) {
  SyntheticRun a;
  SyntheticRun b;
  // Run b is a later run: other stamps, same sequence numbers.
  for (auto& e : b.master.commands_sent) e.command.stamp_ns += 90'000 * kMs;
  for (auto& e : b.slave.commands_received) e.command.stamp_ns += 90'000 * kMs;
  b.slave.header.controller = "direct";
  std::vector<Recording> all = {a.slave, b.master, b.slave, a.master};
  all[0].path = "a-slave";
  all[1].path = "b-master";
  all[2].path = "b-slave";
  all[3].path = "a-master";
  const std::vector<RunRecordings> runs = pair_runs(all);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].slave->path, "a-slave");
  EXPECT_EQ(runs[0].master->path, "a-master");
  EXPECT_EQ(runs[1].slave->path, "b-slave");
  EXPECT_EQ(runs[1].master->path, "b-master");

  all[1].header.role = "operator";
  EXPECT_THROW(pair_runs(all), std::runtime_error);
}

TEST(RecordingAnalysis, RunsWithEqualStampsPairOneToOne) {
  // Replayed or tool-written runs may share every stamp: each slave takes a
  // master no earlier slave took, and a master left over still serves.
  SyntheticRun a;
  SyntheticRun b;
  a.master.path = "a-master";
  b.master.path = "b-master";
  a.slave.path = "a-slave";
  b.slave.path = "b-slave";
  SyntheticRun c;
  c.slave.path = "c-slave";
  const std::vector<Recording> all = {a.master, b.master, a.slave, b.slave, c.slave};
  const std::vector<RunRecordings> runs = pair_runs(all);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].master->path, "a-master");
  EXPECT_EQ(runs[1].master->path, "b-master");
  EXPECT_EQ(runs[2].slave->path, "c-slave");
  EXPECT_EQ(runs[2].master->path, "a-master");  // both taken: the first that sent it
}

TEST(ReportText, ShellJoinQuotesWhatAShellWouldSplit) {
  EXPECT_EQ(shell_join({"ffteleop", "report", "out/a.rec", "--out", "x=1,y:2@%+"}),
            "ffteleop report out/a.rec --out x=1,y:2@%+");
  EXPECT_EQ(shell_join({"--set", "name=two words", "", "it's", "$HOME", "a\"b"}),
            "--set 'name=two words' '' 'it'\\''s' '$HOME' 'a\"b'");
}

TEST(ReportText, ScenarioChangesNameEachChangedField) {
  Scenario s = preset_scenario("paper");
  EXPECT_TRUE(scenario_changes(s, s).empty());
  s.name = "renamed";  // not a parameter
  s.simulation.duration_s = 16;
  s.backstepping.rbf_eps.axes[0].count = 5;  // position_m
  s.command_filter.mode = CommandFilterMode::kExact;
  EXPECT_EQ(scenario_changes(s, preset_scenario("paper")),
            (std::vector<std::string>{"simulation.duration_s: 60 -> 16",
                                      "command_filter.mode: FILTERED -> EXACT",
                                      "backstepping.rbf_eps.position_m.count: 7 -> 5"}));
  EXPECT_EQ(scenario_changes(preset_scenario("paper-calibrated"), preset_scenario("paper")),
            (std::vector<std::string>{"backstepping.beta_eps: 0.1 -> 10000",
                                      "backstepping.beta_alpha: 0.1 -> 10000"}));
}

TEST(ReportText, AReportOfOneControllerSaysWhichAreMissing) {
  const SyntheticRun run;
  const RunAnalysis a = analyze_run({&run.master, &run.slave});
  RecordingReportInput input;
  input.command_line = "ffteleop report master.ffrec slave.ffrec --no-plot";
  input.working_directory = "/somewhere";
  input.recording_count = 2;
  input.runs.push_back({&a, "tuning", "trace-tuning.csv", "delays-tuning.csv", ""});
  input.figures_note = "not drawn (`--no-plot`)";
  const std::string md = recording_report_markdown(input);
  for (const char* expected :
       {"# ffteleop report: live recordings\n", "\n## Metrics\n", "| `tuning` | `slave.ffrec` |",
        "these recordings lack `direct` and `backstepping`.",
        "| forward: master → slave (commands) | 1000 | 104.500 | 104.000 | 108.000 | 109.000 | "
        "109.000 |",
        "None: not drawn (`--no-plot`).", "No delay histograms: not drawn (`--no-plot`).",
        "[delays-tuning.csv](delays-tuning.csv)",
        "```sh\nffteleop report master.ffrec slave.ffrec --no-plot\n```",
        "working directory `/somewhere`",
        "```pbtxt\nname: \"paper\"\nsimulation {\n  duration_s: "
        "0.5\n"}) {
    EXPECT_NE(md.find(expected), std::string::npos) << expected << "\n---\n" << md;
  }
  EXPECT_EQ(md.find("## Warnings"), std::string::npos);
  EXPECT_EQ(md.find("!["), std::string::npos);
}

TEST(RecordingAnalysis, ReportsTruncatedAndUnclosedRecordings) {
  SyntheticRun run;
  run.slave.events.pop_back();  // no STOP: killed
  run.master.stop = ReadStop::kTruncated;
  run.master.stop_offset = 1234;
  run.master.stop_detail = "record at byte 1234: declares 230 bytes but the file ends after 7";
  const RunAnalysis a = analyze_run({&run.master, &run.slave});
  ASSERT_EQ(a.warnings.size(), 2u);
  EXPECT_NE(a.warnings[0].find("STOP"), std::string::npos) << a.warnings[0];
  EXPECT_NE(a.warnings[1].find("truncated"), std::string::npos) << a.warnings[1];
  EXPECT_NE(a.warnings[1].find("1234"), std::string::npos) << a.warnings[1];
  EXPECT_FALSE(a.slave_side->closed);
}

// ------------------------------------------------- through files and the CLI

class Report : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string(info->test_suite_name()) + "." +
                                             info->name() + "." + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }

  int report(std::vector<std::string> args) {
    args.insert(args.begin(), "report");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    return run_report_command(static_cast<int>(argv.size()), argv.data());
  }

  fs::path dir_;
};

// Keeps every row; a row's diagnostics are valid only during on_row(), so
// they are copied, and the rows point at the copies once the run is over.
class CollectRows final : public TraceObserver {
 public:
  void on_start(std::span<const DiagnosticSpec> specs) override {
    for (const DiagnosticSpec& d : specs) names.emplace_back(d.name);
  }
  void on_row(const TraceRow& row) override {
    rows.push_back(row);
    values.emplace_back();
    values.back().assign(row.diagnostics);
  }
  void finish() {
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].diagnostics = values[i].view();
  }
  std::vector<TraceRow> rows;
  std::vector<DiagnosticValues> values;
  std::vector<std::string> names;
};

// The offline simulator's run of the paper scenario replayed as a live run's
// recordings (stamps shifted to kT0): the report must give the simulator's
// metrics and its trace CSV byte for byte.
// `csv` without the named columns (found by the header).
std::string without_columns(const std::string& csv, const std::vector<std::string>& names) {
  std::istringstream lines(csv);
  std::string out;
  std::vector<bool> keep;
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos;
         start = comma + 1) {
      cells.push_back(line.substr(start, comma - start));
    }
    cells.push_back(line.substr(start));
    if (keep.empty()) {
      for (const std::string& cell : cells) {
        keep.push_back(std::find(names.begin(), names.end(), cell) == names.end());
      }
    }
    std::string kept;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i >= keep.size() || keep[i]) kept += (kept.empty() ? "" : ",") + cells[i];
    }
    out += kept + "\n";
  }
  return out;
}

TEST_F(Report, ARecordedRunGivesTheSimulatorsTraceAndMetrics) {
  const Scenario scenario = preset_scenario("paper");
  const std::string kind = "tuning";  // declares diagnostics, which must survive the recording
  CollectRows collected;
  const SimulationResult sim = Simulator(scenario, kind).run(&collected);
  collected.finish();
  ASSERT_FALSE(collected.names.empty());
  {
    TraceCsvWriter csv((dir_ / "sim.csv").string());
    csv.set_diagnostic_names(collected.names);
    for (const TraceRow& row : collected.rows) csv.on_row(row);
    csv.close();
  }

  RecordingWriterOptions sync;
  sync.synchronous = true;
  RecordingHeader h = this_process_header();
  h.controller = kind;
  h.diagnostic_names = collected.names;
  h.scenario_text = to_text(scenario);
  h.loop_period_ns = kMs;
  h.role = "master";
  const std::string master_path = (dir_ / "master.ffrec").string();
  const std::string slave_path = (dir_ / "slave.ffrec").string();
  {
    RecordingWriter master(master_path, h, sync);
    h.role = "slave";
    RecordingWriter slave(slave_path, h, sync);
    std::uint64_t last_applied = 0;
    for (std::size_t k = 0; k < collected.rows.size(); ++k) {
      const TraceRow& row = collected.rows[k];
      const std::int64_t now = kT0 + static_cast<std::int64_t>(k) * kMs;
      ForceCommand sent{k + 1,
                        now,
                        row.operator_output.force_n,
                        row.operator_output.force_dot_nps,
                        row.operator_output.force_ddot_nps2,
                        row.operator_output.phase};
      ASSERT_TRUE(master.command_sent(sent, now));
      ForceCommand applied = row.applied_command;
      applied.stamp_ns += kT0;
      if (applied.seq != last_applied && applied.seq != 0) {
        ASSERT_TRUE(slave.command_received({applied, applied.stamp_ns, now, true}));
        last_applied = applied.seq;
      }
      ASSERT_TRUE(slave.slave_step(
          {now, row.slave, applied, SlaveStatus::kActive, 1.0, collected.values[k], 0, {}}));
    }
    master.close();
    slave.close();
  }

  const fs::path out = dir_ / "report";
  testing::internal::CaptureStdout();
  const int status =
      report({slave_path, master_path, "--out", out.string(), "--json", "--no-plot", "--no-html"});
  const std::string stdout_text = testing::internal::GetCapturedStdout();
  ASSERT_EQ(status, 0);

  // The master records no per-tick displayed flow: the position drift and
  // the trace's master-side passivity columns are unknown from recordings
  // (docs/passivity.md, "Transparency metrics"); everything else is equal.
  Metrics expected = sim.metrics;
  expected.max_abs_position_drift_m.reset();
  const std::string expected_json = metrics_to_json(kind, scenario.name, expected) + "\n";
  EXPECT_EQ(stdout_text, expected_json);
  EXPECT_EQ(read_text(out / "metrics.jsonl"), expected_json);
  const std::vector<std::string> master_side = {"xdot_shown_mps", "hand_x_m", "master_w_j"};
  EXPECT_EQ(without_columns(read_text(out / "trace-tuning.csv"), master_side),
            without_columns(read_text(dir_ / "sim.csv"), master_side));

  // The analysis on its own, against MetricsAccumulator fed directly.
  const Recording slave = read_recording(slave_path);
  const Recording master = read_recording(master_path);
  const RunAnalysis a = analyze_run({&master, &slave});
  MetricsAccumulator direct(MetricsConfig::from_scenario(scenario));
  for (const TraceRow& row : collected.rows) {
    direct.add({row.t_s, row.slave.position_m, row.slave.velocity_mps, row.slave.measured_force_n,
                row.slave.control_force_n, row.slave.control_force_dot_nps,
                row.slave.desired.force_n, std::numeric_limits<double>::quiet_NaN(), 0.0});
  }
  EXPECT_EQ(metrics_to_json(kind, scenario.name, *a.metrics),
            metrics_to_json(kind, scenario.name, direct.result()));
  EXPECT_EQ(a.trace.size(), collected.rows.size());

  // 0.1 s each way, as the scenario's constant delays: the slave receives
  // each command 100 ms after it was sent.
  ASSERT_TRUE(a.forward_delay);
  EXPECT_EQ(a.forward_delay->p50_ms, 100.0);
  EXPECT_EQ(a.forward_delay->max_ms, 100.0);
  const std::string delays = read_text(out / "delays.json");
  EXPECT_NE(delays.find("\"master_recording\": \"" + master_path + "\""), std::string::npos);
}

TEST_F(Report, ATruncatedRecordingIsReadUpToItsLastRecordWithAWarning) {
  const SyntheticRun run;
  RecordingWriterOptions sync;
  sync.synchronous = true;
  const std::string path = (dir_ / "slave.ffrec").string();
  {
    RecordingHeader h = run.slave.header;
    RecordingWriter w(path, h, sync);
    for (const auto& e : run.slave.commands_received) w.command_received(e);
    for (const auto& e : run.slave.slave_steps) w.slave_step(e);
    w.close();
  }
  fs::resize_file(path, fs::file_size(path) - 3);  // into the STOP record
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int status = report({path, "--no-plot", "--no-html"});
  const std::string stdout_text = testing::internal::GetCapturedStdout();
  const std::string stderr_text = testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 0);
  EXPECT_NE(stderr_text.find("warning: " + path + ": truncated"), std::string::npos) << stderr_text;
  EXPECT_NE(stdout_text.find("tuning: 501 steps"), std::string::npos) << stdout_text;
  EXPECT_TRUE(fs::exists(dir_ / "trace-tuning.csv"));  // next to the recording
  EXPECT_TRUE(fs::exists(dir_ / "metrics.jsonl"));
  EXPECT_TRUE(fs::exists(dir_ / "delays.json"));
  // The report is written too, and says what was cut.
  const std::string md = read_text(dir_ / "report.md");
  EXPECT_NE(md.find("## Warnings\n\n- " + path + ": truncated"), std::string::npos) << md;
  EXPECT_NE(md.find("| `tuning` | `" + path + "` |"), std::string::npos) << md;
  EXPECT_FALSE(fs::exists(dir_ / "report.html"));  // --no-html
  EXPECT_TRUE(fs::exists(dir_ / "delays-tuning.csv"));
}

TEST_F(Report, HtmlIsWrittenNextToTheMarkdownOrTheScriptSaysWhyNot) {
  if (run_process({python_interpreter(), "-c", "import markdown"}, true).exit_status != 0) {
    GTEST_SKIP() << python_interpreter() << " lacks Python-Markdown (python3-markdown)";
  }
  const fs::path md = dir_ / "some report.md";
  std::ofstream(md) << "# A `title`\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n```sh\nls\n```\n";
  EXPECT_EQ(write_html_report(md.string()), (dir_ / "some report.html").string());
  const std::string html = read_text(dir_ / "some report.html");
  EXPECT_NE(html.find("<title>A title</title>"), std::string::npos) << html;
  EXPECT_NE(html.find("<table>"), std::string::npos) << html;
  EXPECT_NE(html.find("<pre><code class=\"language-sh\">ls"), std::string::npos) << html;

  try {
    write_html_report((dir_ / "absent.md").string());
    FAIL() << "no error for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("markdown_to_html.py: " + (dir_ / "absent.md").string() +
                                         ": no such file"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "absent.html"));
}

// What the HTML page would run or load: every tag outside the page's own
// frame and what Markdown makes, every event-handler attribute, every
// javascript: target. Empty for a harmless page.
std::vector<std::string> active_markup(const std::string& html) {
  static const std::set<std::string> allowed = {
      "!doctype",   "html",  "head",  "meta", "title", "style", "body", "a",
      "blockquote", "br",    "code",  "em",   "h1",    "h2",    "h3",   "h4",
      "h5",         "h6",    "hr",    "img",  "li",    "ol",    "p",    "pre",
      "strong",     "table", "tbody", "td",   "th",    "thead", "tr",   "ul"};
  static const std::regex tag(R"(<\s*/?\s*(!?[A-Za-z][A-Za-z0-9]*)([^>]*)>)");
  static const std::regex handler(R"((^|\s)on[a-z]+\s*=)", std::regex::icase);
  static const std::regex script_url(R"(javascript\s*:)", std::regex::icase);
  std::vector<std::string> found;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), tag); it != std::sregex_iterator();
       ++it) {
    std::string name = (*it)[1];
    std::transform(name.begin(), name.end(), name.begin(), ::tolower);
    const std::string attributes = (*it)[2];
    if (allowed.count(name) == 0 || std::regex_search(attributes, handler) ||
        std::regex_search(attributes, script_url)) {
      found.push_back(it->str());
    }
  }
  return found;
}

bool have_python_markdown() {
  return run_process({python_interpreter(), "-c", "import markdown"}, true).exit_status == 0;
}

// A recording's header holds whatever its writer put there: none of it may
// become markup in report.html, only text.
TEST_F(Report, RecordedStringsComeOutAsTextInTheHtml) {
  if (!have_python_markdown()) GTEST_SKIP() << python_interpreter() << " lacks Python-Markdown";
  const std::string evil = "<script>alert(1)</script><img src=x onerror=alert(2)>";
  SyntheticRun run;
  Scenario scenario = run.scenario;
  scenario.name = "<script>alert(3)</script>";
  for (Recording* r : {&run.master, &run.slave}) {
    RecordingHeader& h = r->header;
    h.host = evil;
    h.ffteleop_version = "0.4.0" + evil;
    h.argv = {"ffteleop-" + h.role, "--set", "name=" + evil, "`|" + evil + "\n[x](javascript:y)"};
    h.command_line = h.argv[0] + " " + h.argv[1] + " " + h.argv[2] + " " + h.argv[3];
    h.scenario_text = to_text(scenario);
  }
  run.master.header.controller = "master|" + evil;  // normally empty
  RecordingWriterOptions sync;
  sync.synchronous = true;
  const std::string slave_path = (dir_ / "slave<img src=x onerror=alert(4)>.ffrec").string();
  const std::string master_path = (dir_ / "master`<b onclick=alert(5)>.ffrec").string();
  {
    RecordingWriter slave(slave_path, run.slave.header, sync);
    for (const auto& e : run.slave.commands_received) slave.command_received(e);
    for (const auto& e : run.slave.slave_steps) slave.slave_step(e);
    slave.close();
    RecordingWriter master(master_path, run.master.header, sync);
    for (const auto& e : run.master.commands_sent) master.command_sent(e.command, e.send_stamp_ns);
    for (const auto& e : run.master.states_received) master.state_received(e);
    master.close();
  }
  const fs::path out = dir_ / "report";
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int status = report({slave_path, master_path, "--no-plot", "--out", out.string()});
  testing::internal::GetCapturedStdout();
  const std::string stderr_text = testing::internal::GetCapturedStderr();
  ASSERT_EQ(status, 0) << stderr_text;

  const std::string html = read_text(out / "report.html");
  ASSERT_FALSE(html.empty());
  for (const std::string& m : active_markup(html)) ADD_FAILURE() << "active markup: " << m;
  // The strings are there, as text.
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;&lt;img src=x onerror=alert(2)&gt;"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("&lt;script&gt;alert(3)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("onerror=alert(4)&gt;.ffrec"), std::string::npos);
  // The Markdown keeps the header's table and the strings readable too.
  const std::string md = read_text(out / "report.md");
  EXPECT_NE(md.find("| host | &lt;script&gt;alert(1)&lt;/script&gt;&lt;img src=x "
                    "onerror=alert(2)&gt; | &lt;script&gt;"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| controller | tuning | master&#124;&lt;script&gt;"), std::string::npos) << md;
}

// Whatever the Markdown holds, markdown_to_html.py passes no HTML through and
// keeps no javascript: target.
TEST_F(Report, TheHtmlCarriesNoMarkupFromTheMarkdown) {
  if (!have_python_markdown()) GTEST_SKIP() << python_interpreter() << " lacks Python-Markdown";
  const fs::path md = dir_ / "raw.md";
  std::ofstream(md) << "# Raw <script>alert(1)</script>\n\n"
                       "<div onclick=\"alert(2)\">a block</div>\n\n"
                       "<script>\nalert(3)\n</script>\n\n"
                       "<iframe src=\"https://example.org\"></iframe>\n\n"
                       "| a | b |\n|---|---|\n| <b onmouseover=alert(4)>x</b> | `<i>` |\n\n"
                       "[a](javascript:alert(5)) [b](JaVa\tScRiPt:alert(6)) "
                       "[c](https://example.org/c) [d](delays-c.csv)\n\n"
                       "![e](javascript:alert(7)) &#60;script&#62;\n";
  const std::string path = write_html_report(md.string());
  const std::string html = read_text(path);
  for (const std::string& m : active_markup(html)) ADD_FAILURE() << "active markup: " << m;
  EXPECT_NE(html.find("<title>Raw &lt;script&gt;alert(1)&lt;/script&gt;</title>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("&lt;div onclick=&quot;alert(2)&quot;&gt;a block&lt;/div&gt;"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("<td><code>&lt;i&gt;</code></td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<a href=\"https://example.org/c\">c</a>"), std::string::npos) << html;
  EXPECT_NE(html.find("<a href=\"delays-c.csv\">d</a>"), std::string::npos) << html;
  EXPECT_NE(html.find("<a>a</a>"), std::string::npos) << "the javascript: link kept its text";
}

TEST_F(Report, BadInputIsAnError) {
  EXPECT_THROW(report({(dir_ / "missing.ffrec").string()}), std::runtime_error);
  std::ofstream(dir_ / "text.ffrec") << "not a recording\n";
  try {
    report({(dir_ / "text.ffrec").string()});
    FAIL() << "accepted a text file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not an ffteleop recording"), std::string::npos);
  }
  EXPECT_ANY_THROW(report({}));
}

}  // namespace
}  // namespace ffteleop

namespace ffteleop {
namespace {

TEST(RecordingAnalysis, DelaysAreEndToEndThroughARelayThatRewritesTheDdsSourceStamp) {
  // ffteleop-netem writes each sample anew: the DDS source timestamp is the
  // relay's write time, 1 ms before reception; the delay counts from stamp_ns.
  SyntheticRun run;
  for (ReceivedCommandEntry& e : run.slave.commands_received) {
    e.source_stamp_ns = e.reception_stamp_ns - kMs;
  }
  for (ReceivedStateEntry& e : run.master.states_received) {
    e.source_stamp_ns = e.reception_stamp_ns - kMs;
  }
  const RunAnalysis a = analyze_run({&run.master, &run.slave});
  ASSERT_TRUE(a.forward_delay && a.backward_delay);
  EXPECT_EQ(a.forward_delay->p50_ms, 104.0);
  EXPECT_EQ(a.backward_delay->p50_ms, 51.0);
}

}  // namespace
}  // namespace ffteleop
