// make_test_recordings OUT_DIR: a master + slave recording pair for each
// controller, as `ffteleop run` lays them out (OUT_DIR/<controller>/
// {master,slave}.rec, scenario.pbtxt), without DDS: the offline simulator's
// run of a short scenario replayed into RecordingWriter with the stamps a live
// run would have. The trajectory and metrics are the simulator's; the link
// delays are its constant ones (0.1 s each way) plus a deterministic
// sub-millisecond spread, as a 1 kHz loop taking samples between its steps
// sees them. Prints one line per recording written.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/live/recording_header.hpp"
#include "common/edge/record/recording_writer.hpp"

namespace {

using namespace ffteleop;
namespace fs = std::filesystem;

constexpr std::int64_t kMs = 1'000'000;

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

// 0 .. 0.9 ms, the same for the same (k, salt), spread over the range.
std::int64_t spread_ns(std::uint64_t k, std::uint64_t salt) {
  std::uint64_t x = (k + 1) * 0x9E3779B97F4A7C15ull ^ salt;
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 29;
  return static_cast<std::int64_t>(x % 900'000);
}

RecordingHeader header(const char* role, const std::string& controller, const Scenario& scenario,
                       std::vector<std::string> argv) {
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  return make_recording_header(role, controller, scenario, static_cast<int>(args.size()),
                               args.data());
}

// t0: the stamp of the master's command seq 1.
void write_pair(const fs::path& dir, const Scenario& scenario, const std::string& kind,
                std::int64_t t0) {
  const std::string& name = kind;
  fs::create_directories(dir);
  const std::string config = (dir / "scenario.pbtxt").string();
  std::ofstream(config) << to_text(scenario);
  const std::string master_path = (dir / "master.rec").string();
  const std::string slave_path = (dir / "slave.rec").string();

  CollectRows collected;
  Simulator(scenario, kind).run(&collected);
  collected.finish();

  RecordingWriterOptions sync;
  sync.synchronous = true;
  // What `ffteleop run` passes, and a --set with a space (the scenario's name).
  RecordingWriter master(master_path,
                         header("master", "", scenario,
                                {"ffteleop-master", "--record", master_path, "--config", config,
                                 "--domain", "0", "--set", "name=" + scenario.name}),
                         sync);
  RecordingWriter slave(
      slave_path,
      header("slave", name, scenario,
             {"ffteleop-slave", "--controller", name, "--record", slave_path, "--config", config,
              "--domain", "1", "--set", "name=" + scenario.name}),
      sync);
  master.event(t0 - 5 * kMs, EventKind::kStart);
  slave.event(t0 - 5 * kMs, EventKind::kStart);
  const std::int64_t backward_ns = seconds_to_ns(scenario.link.backward_delay_s);
  std::uint64_t last_applied = 0;
  for (std::size_t k = 0; k < collected.rows.size(); ++k) {
    const TraceRow& row = collected.rows[k];
    const std::int64_t now = t0 + static_cast<std::int64_t>(k) * kMs;
    const ForceCommand sent{k + 1,
                            now,
                            row.operator_output.force_n,
                            row.operator_output.force_dot_nps,
                            row.operator_output.force_ddot_nps2,
                            row.operator_output.phase};
    master.command_sent(sent, now);
    ForceCommand applied = row.applied_command;
    if (applied.seq != 0) applied.stamp_ns += t0;
    if (applied.seq != last_applied && applied.seq != 0) {
      // Taken some time in the period before the step that applies it.
      const std::int64_t reception = now - spread_ns(k, 1);
      slave.command_received({applied, reception - kMs / 10, reception, true});
      last_applied = applied.seq;
    }
    slave.slave_step(
        {now, row.slave, applied, SlaveStatus::kActive, 1.0, collected.values[k], 0, {}});
    SlaveState state;
    state.seq = k + 1;
    state.stamp_ns = now + 50'000;  // published right after the step
    state.command_seq = applied.seq;
    state.command_stamp_ns = applied.seq != 0 ? applied.stamp_ns : 0;
    state.position_m = row.slave.position_m;
    state.velocity_mps = row.slave.velocity_mps;
    state.acceleration_mps2 = row.slave.acceleration_mps2;
    state.measured_force_n = row.slave.measured_force_n;
    state.control_force_n = row.slave.control_force_n;
    state.desired_force_n = row.slave.desired.force_n;
    slave.state_sent(state);
    const std::int64_t reception = state.stamp_ns + backward_ns + spread_ns(k, 2);
    master.state_received({state, reception - kMs / 10, reception, true});
  }
  master.close();
  slave.close();
  std::cout << master_path << "\n" << slave_path << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_test_recordings OUT_DIR\n";
    return 2;
  }
  try {
    // 16 s instead of 60: a thinner tissue and a nearer wall, so that the run
    // still rises, punctures and collides (every metric but settling defined).
    Scenario scenario = preset_scenario("paper");
    apply_overrides(
        scenario, {"name=short run", "simulation.duration_s=16", "environment.tissue_depth_m=0.005",
                   "environment.wall_position_m=0.009", "operator_model.contact_position_m=0.009"});
    // One run after another, a minute apart, as `ffteleop run --controller all` does them.
    std::int64_t start = 1'765'000'000'000'000'000;
    for (const std::string& kind : controller_registry().names()) {
      write_pair(fs::path(argv[1]) / kind, scenario, kind, start);
      start += 60'000 * kMs;
    }
  } catch (const std::exception& e) {
    std::cerr << "make_test_recordings: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
