// `ffteleop report`'s analysis of live recordings (common/edge/record): pure
// functions from recordings to what the offline simulator produces (trace
// rows, docs/model.md §8 metrics) and to the link's measured delays.
//
// Stamps of the two sides are compared directly, so they assume one clock:
// the same host (`ffteleop run`) or hosts synchronised by PTP/NTP.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/metrics/metrics.hpp"
#include "common/core/scenario/scenario.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/record/recording.hpp"

namespace ffteleop {

// The live run's t = 0: the master's command seq 1, as in the offline
// simulator, whose first command is sent at t = 0.
struct TimeOrigin {
  std::int64_t stamp_ns = 0;
  std::string source;  // how it was found, for the report
};

// From the master recording: the stamp_ns of its CommandSent seq 1. Without
// one, from the slave's received command with the lowest seq:
// stamp_ns − (seq − 1) × period_ns, the master sending one command per period
// (so seq 1 lost on the way costs nothing). The stamp is the command's own
// stamp_ns (the master's clock when sent), the same in both recordings.
// nullopt when neither recording has a command.
std::optional<TimeOrigin> time_origin(const Recording* master, const Recording* slave,
                                      std::int64_t period_ns);

// The scenario a recording ran, parsed from its header over the "paper"
// preset (as --config files are read) and validated. Fields this build does
// not know (a newer writer) are ignored. Throws ConfigError.
Scenario recording_scenario(const Recording& recording);

// The slave's trajectory as the simulator's trace rows: its SlaveStep records
// with t = stamp − origin in [0, duration_s]. operator_output is what the
// master sent at that instant (its newest CommandSent stamped at or before
// the step); NaN without a master recording. Of the passivity layer's view,
// the slave port's W and the energy its controller had burnt by that step
// (SlaveStepEntry::port_energy; docs/passivity.md); the master's side (the
// displayed flow, the hand, its W) is not recorded and stays NaN.
std::vector<TraceRow> slave_trace(const Recording& slave, const Recording* master,
                                  const TimeOrigin& origin, double duration_s);

// docs/model.md §8 metrics of a trajectory, by MetricsAccumulator exactly as the
// offline simulator feeds it: Fd from each row's slave output (what the state
// carries), the dissipated energy from each row's dissipated_j (NaN: 0).
// The master records no per-tick port energy or displayed position, so the
// master's share of the dissipated energy is not counted and the position
// drift is unknown (NaN: max_abs_position_drift_m absent).
Metrics trace_metrics(const std::vector<TraceRow>& rows, const Scenario& scenario);

struct DelayStats {
  std::size_t count = 0;
  double mean_ms = 0.0;  // all 0 when count is 0
  double p50_ms = 0.0;
  double p90_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
};

// Nearest-rank percentiles: pN is the smallest sample with at least N % of
// the samples at or below it, so every figure is a measured value.
DelayStats delay_stats(std::vector<double> samples_ms);

// Every received sample, accepted or not (the link carried it either way):
// reception − the sample's own stamp_ns, set by its sender. End to end: a
// relay in between (ffteleop-netem) rewrites the DDS source timestamp, not
// stamp_ns.
std::vector<double> forward_delays_ms(const Recording& slave);
std::vector<double> backward_delays_ms(const Recording& master);
// State reception − the command_stamp_ns it echoes (states echoing a command).
std::vector<double> round_trip_ms(const Recording& master);

// One measured delay, per sample, as the three functions above compute it.
enum class DelayPath : std::uint8_t {
  kForward,    // master → slave: a command, from the slave's recording
  kBackward,   // slave → master: a state, from the master's recording
  kRoundTrip,  // a state's reception − the command stamp it echoes (master's recording)
};
std::string_view delay_path_name(DelayPath path);  // "forward", "backward", "round_trip"

struct DelaySample {
  DelayPath path = DelayPath::kForward;
  std::uint64_t seq = 0;                // the command's (forward, round trip) or state's seq
  std::int64_t reception_stamp_ns = 0;  // when the receiving side took the sample
  double delay_ms = 0.0;
  bool accepted = true;  // whether the receiver's validator accepted the sample
};

// Every delay sample of a run: the slave's forward delays, then the master's
// backward delays, then its round trips, each in file order; the samples of
// one path are exactly forward_delays_ms(), backward_delays_ms() and
// round_trip_ms(). Either recording may be null.
std::vector<DelaySample> delay_samples(const Recording* master, const Recording* slave);

// The samples as CSV: header "path,seq,t_s,delay_ms,accepted", then one line
// per sample; t_s is the reception relative to `origin` in seconds (empty
// without an origin), accepted is 1 or 0. Delays are exact (ns resolution).
std::string delay_samples_csv(const std::vector<DelaySample>& samples,
                              const std::optional<TimeOrigin>& origin);

// What one side's recording says about the run's health.
struct SideSummary {
  std::uint64_t records = 0;  // complete records, the header included
  ReadStop stop = ReadStop::kNone;
  std::string stop_detail;
  bool closed = false;        // ends with the writer's STOP
  std::uint64_t dropped = 0;  // entries the writer dropped (STOP's count, else WRITER_DROPPED's)
  std::uint64_t samples_received = 0;                        // commands (slave) or states (master)
  std::array<std::uint64_t, kRejectReasonCount> rejected{};  // by RejectReason
  std::array<std::uint64_t, kEventKindCount + 1> events{};   // by EventKind number; [0]: unknown
  // Slave only, over the trajectory window: time spent in SAFE_HOLD and FAULT
  // (each step counts until the next one).
  double safe_hold_s = 0.0;
  double fault_s = 0.0;
};

SideSummary summarize_side(const Recording& recording);
// Adds the time spent in each status between t = 0 and duration_s.
void add_status_times(SideSummary& summary, const Recording& slave, const TimeOrigin& origin,
                      double duration_s);

// One live run: a slave recording and the master recording that sent its
// commands; either may be absent.
struct RunRecordings {
  const Recording* master = nullptr;
  const Recording* slave = nullptr;
};

// Each slave goes with the master whose CommandSent include the slave's first
// received command (same seq and stamp), preferring a master no earlier slave
// took; masters that sent to no slave given form runs of their own. Throws std::runtime_error for a
// role other than "master" or "slave".
std::vector<RunRecordings> pair_runs(const std::vector<Recording>& recordings);

struct RunAnalysis {
  RunRecordings recordings;
  std::string controller;  // the slave's header, else the master's
  std::optional<TimeOrigin> origin;
  std::optional<Scenario> scenario;  // the slave's
  // The slave's trajectory; each row's diagnostics point into the slave
  // Recording, which must outlive the rows.
  std::vector<TraceRow> trace;
  std::vector<std::string> diagnostic_names;  // of the rows' diagnostics (the slave's header)
  std::optional<Metrics> metrics;             // runs with a slave
  std::optional<DelayStats> forward_delay, backward_delay, round_trip;
  std::optional<SideSummary> slave_side, master_side;
  std::vector<std::string> warnings;  // one line each, for stderr
};

// Throws ConfigError for a bad scenario in the slave's header and
// std::runtime_error for an unknown controller name there.
RunAnalysis analyze_run(const RunRecordings& run);

// delays.json: {"runs": [one object per run]}, one run per line.
std::string delays_to_json(const std::vector<RunAnalysis>& runs);

}  // namespace ffteleop
