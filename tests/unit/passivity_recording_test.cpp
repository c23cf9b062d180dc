// The passivity layer's fields in recordings (docs/recording.md): the samples'
// energy_in_j and wave_sqrt_w and the slave step's port energy round-trip
// through the writer and the reader; records without them (older
// recordings, or no passivity layer) read as 0; the recording analysis feeds
// Fd and the recorded dissipated energy to the metrics.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/record_codec.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "common/edge/record/recording_writer.hpp"
#include "lab/analysis/recording_analysis.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

ForceCommand command_with_fields() {
  ForceCommand c;
  c.seq = 3;
  c.stream_id = 11;
  c.force_n = 0.25;
  c.energy_in_j = 1.5e-5;
  c.wave_sqrt_w = -0.0123;
  return c;
}

SlaveState state_with_fields() {
  SlaveState s;
  s.seq = 4;
  s.stream_id = 12;
  s.energy_in_j = 2.5e-6;
  s.wave_sqrt_w = 0.0456;
  return s;
}

TEST(PassivityRecording, FieldsAndPortEnergyRoundTripThroughWriterAndReader) {
  const fs::path path =
      fs::path(::testing::TempDir()) / ("passivity_recording_" + std::to_string(getpid()) + ".rec");
  fs::remove(path);
  const ForceCommand c = command_with_fields();
  const SlaveState s = state_with_fields();
  SlaveStepEntry step;
  step.applied = c;
  step.port_energy = {1e-5, 2e-5, 3e-6, 4e-7, -0.001};
  SlaveStepEntry plain_step;  // no passivity layer: the port energy all 0
  {
    RecordingHeader header = this_process_header();
    header.role = "slave";
    RecordingWriter w(path.string(), header);
    ASSERT_TRUE(w.command_sent(c, 7));
    ASSERT_TRUE(w.command_received({c, 1, 2, true, RejectReason::kNone}));
    ASSERT_TRUE(w.state_sent(s));
    ASSERT_TRUE(w.state_received({s, 1, 2, true, RejectReason::kNone}));
    ASSERT_TRUE(w.slave_step(step));
    ASSERT_TRUE(w.slave_step(plain_step));
    w.close();
  }
  const Recording r = read_recording(path.string());
  fs::remove(path);
  ASSERT_EQ(r.stop, ReadStop::kEndOfFile) << r.stop_detail;
  ASSERT_EQ(r.commands_sent.size(), 1u);
  ASSERT_EQ(r.commands_received.size(), 1u);
  ASSERT_EQ(r.states_sent.size(), 1u);
  ASSERT_EQ(r.states_received.size(), 1u);
  ASSERT_EQ(r.slave_steps.size(), 2u);
  for (const ForceCommand* read :
       {&r.commands_sent[0].command, &r.commands_received[0].command, &r.slave_steps[0].applied}) {
    EXPECT_EQ(read->energy_in_j, c.energy_in_j);
    EXPECT_EQ(read->wave_sqrt_w, c.wave_sqrt_w);
  }
  for (const SlaveState* read : {&r.states_sent[0].state, &r.states_received[0].state}) {
    EXPECT_EQ(read->energy_in_j, s.energy_in_j);
    EXPECT_EQ(read->wave_sqrt_w, s.wave_sqrt_w);
  }
  const PortEnergy& e = r.slave_steps[0].port_energy;
  EXPECT_EQ(e.in_j, 1e-5);
  EXPECT_EQ(e.out_j, 2e-5);
  EXPECT_EQ(e.dissipated_j, 3e-6);
  EXPECT_EQ(e.observed_j, 4e-7);
  EXPECT_EQ(e.correction, -0.001);
  const PortEnergy& none = r.slave_steps[1].port_energy;
  EXPECT_EQ(none.in_j, 0.0);
  EXPECT_EQ(none.dissipated_j, 0.0);
  EXPECT_EQ(none.correction, 0.0);
}

// Without a passivity layer the step's record is as small as before the
// field existed (the all-zero port energy is not written), and a record
// without the fields, as an older writer wrote it, reads them as 0.
TEST(PassivityRecording, RecordsWithoutTheFieldsReadAsZero) {
  SlaveStepEntry plain;
  plain.applied.seq = 9;
  record::Record m;
  record_codec::to_proto(RecordBody(plain), m);
  EXPECT_FALSE(m.slave_step().has_port_energy());

  SlaveStepEntry with;
  with.applied = command_with_fields();
  with.port_energy.dissipated_j = 1e-6;
  record_codec::to_proto(RecordBody(with), m);
  ASSERT_TRUE(m.slave_step().has_port_energy());
  // An older writer's record: no energy fields at all.
  m.mutable_slave_step()->clear_port_energy();
  m.mutable_slave_step()->mutable_applied()->clear_energy_in_j();
  m.mutable_slave_step()->mutable_applied()->clear_wave_sqrt_w();
  record::Record parsed;
  ASSERT_TRUE(parsed.ParseFromString(m.SerializeAsString()));
  const std::optional<RecordBody> body = record_codec::body_from_proto(parsed);
  ASSERT_TRUE(body && std::holds_alternative<SlaveStepEntry>(*body));
  const SlaveStepEntry& read = std::get<SlaveStepEntry>(*body);
  EXPECT_EQ(read.applied.seq, with.applied.seq);
  EXPECT_EQ(read.applied.energy_in_j, 0.0);
  EXPECT_EQ(read.applied.wave_sqrt_w, 0.0);
  EXPECT_EQ(read.port_energy.dissipated_j, 0.0);
  EXPECT_EQ(read.port_energy.in_j, 0.0);
}

// trace_metrics as analyze_run calls it: the force error from each row's Fd,
// the dissipated energy from the recorded port energy (the last value),
// no position drift (the master records none).
TEST(PassivityRecording, TraceMetricsTakeFdAndTheRecordedDissipatedEnergy) {
  std::vector<TraceRow> rows(3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].t_s = 0.001 * static_cast<double>(i);
    rows[i].slave.measured_force_n = 0.003;
    rows[i].slave.desired.force_n = 0.001;  // error 2 mN on every row
  }
  const Scenario scenario = preset_scenario("paper");
  // Rows without the port's energy (NaN): nothing dissipated.
  EXPECT_EQ(trace_metrics(rows, scenario).dissipated_energy_j, 0.0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].dissipated_j = 1e-6 * static_cast<double>(i);
  }
  const Metrics m = trace_metrics(rows, scenario);
  EXPECT_NEAR(m.force_error_rms_n, 0.002, 1e-12);
  EXPECT_EQ(m.dissipated_energy_j, 2e-6);
  EXPECT_FALSE(m.max_abs_position_drift_m);
}

}  // namespace
}  // namespace ffteleop
