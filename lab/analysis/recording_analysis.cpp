#include "lab/analysis/recording_analysis.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "common/core/control/controller_registry.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/config/scenario_proto.hpp"
#include "lab/analysis/metrics_json.hpp"

namespace ffteleop {

namespace {

namespace pb = google::protobuf;

class FirstError : public pb::io::ErrorCollector {
 public:
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (message_.empty()) {
      message_ = std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
    }
  }
  const std::string& message() const { return message_; }

 private:
  std::string message_;
};

double ns_to_ms(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string delay_json(const std::optional<DelayStats>& d) {
  if (!d) return "null";
  return "{\"count\": " + std::to_string(d->count) + ", \"mean\": " + json_number(d->mean_ms) +
         ", \"p50\": " + json_number(d->p50_ms) + ", \"p90\": " + json_number(d->p90_ms) +
         ", \"p99\": " + json_number(d->p99_ms) + ", \"max\": " + json_number(d->max_ms) + "}";
}

std::string side_json(const std::optional<SideSummary>& s, bool slave) {
  if (!s) return "null";
  std::string out = "{\"records\": " + std::to_string(s->records) +
                    ", \"stop\": " + json_string(std::string(read_stop_name(s->stop))) +
                    ", \"closed\": " + (s->closed ? "true" : "false") +
                    ", \"dropped\": " + std::to_string(s->dropped) + ", \"" +
                    (slave ? "commands_received" : "states_received") +
                    "\": " + std::to_string(s->samples_received) + ", \"rejected\": {";
  for (int r = 1; r < kRejectReasonCount; ++r) {
    out += (r > 1 ? ", " : "") +
           json_string(std::string(reject_reason_name(static_cast<RejectReason>(r)))) + ": " +
           std::to_string(s->rejected[r]);
  }
  out += "}, \"events\": {";
  for (int k = 1; k <= kEventKindCount; ++k) {
    out += (k > 1 ? ", " : "") +
           json_string(std::string(event_kind_name(static_cast<EventKind>(k)))) + ": " +
           std::to_string(s->events[k]);
  }
  out += "}";
  if (s->events[0] > 0) out += ", \"unknown_events\": " + std::to_string(s->events[0]);
  if (slave) {
    out += ", \"safe_hold_s\": " + json_number(s->safe_hold_s) +
           ", \"fault_s\": " + json_number(s->fault_s);
  }
  return out + "}";
}

std::string warning_about_reading(const Recording& r) {
  switch (r.stop) {
    case ReadStop::kTruncated:
    case ReadStop::kCorrupt:
    case ReadStop::kIoError:
      return r.path + ": " + std::string(read_stop_name(r.stop)) + ", read " +
             std::to_string(r.records_read) + " records up to byte " +
             std::to_string(r.stop_offset) + " (" + r.stop_detail + ")";
    default:
      break;
  }
  if (r.events.empty() || r.events.back().kind != EventKind::kStop) {
    return r.path + ": does not end with the writer's STOP event: its process did not close it";
  }
  return {};
}

}  // namespace

std::optional<TimeOrigin> time_origin(const Recording* master, const Recording* slave,
                                      std::int64_t period_ns) {
  const ForceCommand* first = nullptr;
  std::string whose;
  if (master != nullptr) {
    for (const SentCommandEntry& e : master->commands_sent) {
      if (e.command.seq > 0 && (first == nullptr || e.command.seq < first->seq)) {
        first = &e.command;
      }
    }
    whose = "master's";
  }
  if (first == nullptr && slave != nullptr) {
    for (const ReceivedCommandEntry& e : slave->commands_received) {
      if (e.command.seq > 0 && (first == nullptr || e.command.seq < first->seq)) {
        first = &e.command;
      }
    }
    whose = "slave's received";
  }
  if (first == nullptr) return std::nullopt;
  TimeOrigin origin;
  if (first->seq <= 1) {
    origin.stamp_ns = first->stamp_ns;
    origin.source = whose + " command seq 1";
  } else {
    const std::uint64_t periods = first->seq - 1;
    origin.stamp_ns = first->stamp_ns - static_cast<std::int64_t>(periods) * period_ns;
    origin.source = whose + " command seq " + std::to_string(first->seq) + " minus " +
                    std::to_string(periods) + " periods";
  }
  return origin;
}

Scenario recording_scenario(const Recording& recording) {
  const std::string source = recording.path + ": header scenario";
  pb::TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);
  parser.AllowUnknownField(true);
  config::Scenario proto;
  if (!parser.ParseFromString(recording.header.scenario_text, &proto)) {
    throw ConfigError(source + ":" + errors.message());
  }
  Scenario s = from_proto(proto, preset_scenario("paper"));
  validate(s, source);
  return s;
}

std::vector<TraceRow> slave_trace(const Recording& slave, const Recording* master,
                                  const TimeOrigin& origin, double duration_s) {
  const std::int64_t end_ns = seconds_to_ns(duration_s);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const OperatorOutput unknown{kNaN, kNaN, kNaN, OperatorPhase::kMove};
  std::size_t next_sent = 0;  // master->commands_sent are in stamp order
  const OperatorOutput* sent = &unknown;
  OperatorOutput last_sent;
  std::vector<TraceRow> rows;
  for (const SlaveStepEntry& step : slave.slave_steps) {
    const std::int64_t t_ns = step.stamp_ns - origin.stamp_ns;
    if (t_ns < 0 || t_ns > end_ns) continue;
    if (master != nullptr) {
      while (next_sent < master->commands_sent.size() &&
             master->commands_sent[next_sent].command.stamp_ns <= step.stamp_ns) {
        const ForceCommand& c = master->commands_sent[next_sent++].command;
        last_sent = {c.force_n, c.force_dot_nps, c.force_ddot_nps2, c.phase};
        sent = &last_sent;
      }
    }
    // The same double the simulator computes for t (integer ns times 1e-9).
    TraceRow row{static_cast<double>(t_ns) * 1e-9, step.out, step.applied, *sent,
                 step.diagnostics.view()};
    row.slave_observed_j = step.port_energy.observed_j;
    row.dissipated_j = step.port_energy.dissipated_j;
    rows.push_back(row);
  }
  return rows;
}

Metrics trace_metrics(const std::vector<TraceRow>& rows, const Scenario& scenario) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  MetricsAccumulator metrics(MetricsConfig::from_scenario(scenario));
  for (const TraceRow& r : rows) {
    metrics.add({r.t_s, r.slave.position_m, r.slave.velocity_mps, r.slave.measured_force_n,
                 r.slave.control_force_n, r.slave.control_force_dot_nps, r.slave.desired.force_n,
                 kNaN, r.dissipated_j});
  }
  return metrics.result();
}

DelayStats delay_stats(std::vector<double> samples_ms) {
  DelayStats d;
  d.count = samples_ms.size();
  if (samples_ms.empty()) return d;
  std::sort(samples_ms.begin(), samples_ms.end());
  double sum = 0.0;
  for (const double v : samples_ms) sum += v;
  const std::size_t n = samples_ms.size();
  // Rank ⌈p·n/100⌉, 1-based, in integers so that p50 of 1000 samples is exactly the 500th.
  const auto percentile = [&](std::size_t p) {
    const std::size_t rank = std::max<std::size_t>(1, (p * n + 99) / 100);
    return samples_ms[rank - 1];
  };
  d.mean_ms = sum / static_cast<double>(n);
  d.p50_ms = percentile(50);
  d.p90_ms = percentile(90);
  d.p99_ms = percentile(99);
  d.max_ms = samples_ms.back();
  return d;
}

std::vector<double> forward_delays_ms(const Recording& slave) {
  std::vector<double> out;
  out.reserve(slave.commands_received.size());
  for (const ReceivedCommandEntry& e : slave.commands_received) {
    out.push_back(ns_to_ms(e.reception_stamp_ns - e.command.stamp_ns));
  }
  return out;
}

std::vector<double> backward_delays_ms(const Recording& master) {
  std::vector<double> out;
  out.reserve(master.states_received.size());
  for (const ReceivedStateEntry& e : master.states_received) {
    out.push_back(ns_to_ms(e.reception_stamp_ns - e.state.stamp_ns));
  }
  return out;
}

std::vector<double> round_trip_ms(const Recording& master) {
  std::vector<double> out;
  out.reserve(master.states_received.size());
  for (const ReceivedStateEntry& e : master.states_received) {
    // A slave that has applied no command yet echoes seq 0.
    if (e.state.command_seq == 0) continue;
    out.push_back(ns_to_ms(e.reception_stamp_ns - e.state.command_stamp_ns));
  }
  return out;
}

std::string_view delay_path_name(DelayPath path) {
  switch (path) {
    case DelayPath::kForward:
      return "forward";
    case DelayPath::kBackward:
      return "backward";
    case DelayPath::kRoundTrip:
      return "round_trip";
  }
  return "?";
}

std::vector<DelaySample> delay_samples(const Recording* master, const Recording* slave) {
  std::vector<DelaySample> out;
  if (slave != nullptr) {
    for (const ReceivedCommandEntry& e : slave->commands_received) {
      out.push_back({DelayPath::kForward, e.command.seq, e.reception_stamp_ns,
                     ns_to_ms(e.reception_stamp_ns - e.command.stamp_ns), e.accepted});
    }
  }
  if (master != nullptr) {
    for (const ReceivedStateEntry& e : master->states_received) {
      out.push_back({DelayPath::kBackward, e.state.seq, e.reception_stamp_ns,
                     ns_to_ms(e.reception_stamp_ns - e.state.stamp_ns), e.accepted});
    }
    for (const ReceivedStateEntry& e : master->states_received) {
      if (e.state.command_seq == 0) continue;  // as round_trip_ms()
      out.push_back({DelayPath::kRoundTrip, e.state.command_seq, e.reception_stamp_ns,
                     ns_to_ms(e.reception_stamp_ns - e.state.command_stamp_ns), e.accepted});
    }
  }
  return out;
}

std::string delay_samples_csv(const std::vector<DelaySample>& samples,
                              const std::optional<TimeOrigin>& origin) {
  std::string out = "path,seq,t_s,delay_ms,accepted\n";
  out.reserve(out.size() + samples.size() * 48);
  char buf[128];
  for (const DelaySample& d : samples) {
    char t[40] = "";
    if (origin) {
      std::snprintf(t, sizeof t, "%.9f",
                    static_cast<double>(d.reception_stamp_ns - origin->stamp_ns) * 1e-9);
    }
    const std::string_view path = delay_path_name(d.path);
    std::snprintf(buf, sizeof buf, "%.*s,%llu,%s,%.6f,%d\n", static_cast<int>(path.size()),
                  path.data(), static_cast<unsigned long long>(d.seq), t, d.delay_ms,
                  d.accepted ? 1 : 0);
    out += buf;
  }
  return out;
}

SideSummary summarize_side(const Recording& r) {
  SideSummary s;
  s.records = r.records_read;
  s.stop = r.stop;
  s.stop_detail = r.stop_detail;
  const auto reject = [&s](bool accepted, RejectReason reason) {
    const auto index = static_cast<std::size_t>(reason);
    if (!accepted && index < s.rejected.size()) ++s.rejected[index];
  };
  for (const ReceivedCommandEntry& e : r.commands_received) reject(e.accepted, e.reject_reason);
  for (const ReceivedStateEntry& e : r.states_received) reject(e.accepted, e.reject_reason);
  s.samples_received = r.commands_received.size() + r.states_received.size();
  std::uint64_t dropped_events = 0;
  for (const EventEntry& e : r.events) {
    const auto k = static_cast<std::size_t>(e.kind);
    ++s.events[k >= 1 && k < s.events.size() ? k : 0];
    if (e.kind == EventKind::kWriterDropped) dropped_events += static_cast<std::uint64_t>(e.value);
  }
  s.closed = !r.events.empty() && r.events.back().kind == EventKind::kStop;
  s.dropped = s.closed ? static_cast<std::uint64_t>(r.events.back().value) : dropped_events;
  return s;
}

void add_status_times(SideSummary& summary, const Recording& slave, const TimeOrigin& origin,
                      double duration_s) {
  const std::int64_t end_ns = seconds_to_ns(duration_s);
  const SlaveStepEntry* previous = nullptr;
  for (const SlaveStepEntry& step : slave.slave_steps) {
    const std::int64_t t_ns = step.stamp_ns - origin.stamp_ns;
    if (t_ns < 0 || t_ns > end_ns) continue;
    if (previous != nullptr) {
      const double dt_s = static_cast<double>(step.stamp_ns - previous->stamp_ns) * 1e-9;
      if (previous->status == SlaveStatus::kSafeHold) summary.safe_hold_s += dt_s;
      if (previous->status == SlaveStatus::kFault) summary.fault_s += dt_s;
    }
    previous = &step;
  }
}

std::vector<RunRecordings> pair_runs(const std::vector<Recording>& recordings) {
  std::vector<const Recording*> masters;
  std::vector<const Recording*> slaves;
  for (const Recording& r : recordings) {
    if (r.header.role == "master") {
      masters.push_back(&r);
    } else if (r.header.role == "slave") {
      slaves.push_back(&r);
    } else {
      throw std::runtime_error(r.path + ": header role '" + r.header.role +
                               "': expected master or slave");
    }
  }
  const auto sent_by = [](const Recording& master, const ReceivedCommandEntry& received) {
    return std::any_of(master.commands_sent.begin(), master.commands_sent.end(),
                       [&](const SentCommandEntry& e) {
                         return e.command.seq == received.command.seq &&
                                e.command.stamp_ns == received.command.stamp_ns;
                       });
  };
  std::vector<RunRecordings> runs;
  std::vector<bool> paired(masters.size(), false);
  for (const Recording* slave : slaves) {
    RunRecordings run{nullptr, slave};
    if (!slave->commands_received.empty()) {
      // A master not yet paired first: runs with equal stamps (replayed, or
      // written by a tool) then still pair one to one.
      for (const bool reuse : {false, true}) {
        for (std::size_t i = 0; i < masters.size() && run.master == nullptr; ++i) {
          if (paired[i] == reuse && sent_by(*masters[i], slave->commands_received.front())) {
            run.master = masters[i];
            paired[i] = true;
          }
        }
      }
    }
    runs.push_back(run);
  }
  for (std::size_t i = 0; i < masters.size(); ++i) {
    if (!paired[i]) runs.push_back({masters[i], nullptr});
  }
  return runs;
}

RunAnalysis analyze_run(const RunRecordings& run) {
  RunAnalysis a;
  a.recordings = run;
  for (const Recording* r : {run.slave, run.master}) {
    if (r == nullptr) continue;
    if (std::string w = warning_about_reading(*r); !w.empty()) a.warnings.push_back(std::move(w));
  }
  if (run.master != nullptr) {
    a.controller = run.master->header.controller;
    a.backward_delay = delay_stats(backward_delays_ms(*run.master));
    a.round_trip = delay_stats(round_trip_ms(*run.master));
    a.master_side = summarize_side(*run.master);
  }
  if (run.slave == nullptr) {
    a.origin = time_origin(run.master, nullptr, run.master->header.loop_period_ns);
    return a;
  }
  const Recording& slave = *run.slave;
  a.controller = slave.header.controller;
  a.diagnostic_names = slave.header.diagnostic_names;
  if (controller_registry().find(a.controller) == nullptr) {
    throw std::runtime_error(slave.path + ": header controller: " +
                             controller_registry().unknown_name_message(a.controller));
  }
  if (slave.header.scenario_text.empty()) {
    a.warnings.push_back(slave.path + ": header has no scenario: assuming the 'paper' preset");
  }
  a.scenario = recording_scenario(slave);
  std::int64_t period_ns = seconds_to_ns(a.scenario->simulation.step_s);
  if (run.master != nullptr && run.master->header.loop_period_ns > 0) {
    period_ns = run.master->header.loop_period_ns;
  }
  a.origin = time_origin(run.master, &slave, period_ns);
  a.forward_delay = delay_stats(forward_delays_ms(slave));
  a.slave_side = summarize_side(slave);
  if (a.origin) {
    a.trace = slave_trace(slave, run.master, *a.origin, a.scenario->simulation.duration_s);
    add_status_times(*a.slave_side, slave, *a.origin, a.scenario->simulation.duration_s);
  } else {
    a.warnings.push_back(slave.path + ": received no command, so there is no t = 0: no trajectory");
  }
  a.metrics = trace_metrics(a.trace, *a.scenario);
  if (a.slave_side->dropped > 0) {
    a.warnings.push_back(slave.path + ": its writer dropped " +
                         std::to_string(a.slave_side->dropped) + " entries (ring full)");
  }
  if (a.master_side && a.master_side->dropped > 0) {
    a.warnings.push_back(run.master->path + ": its writer dropped " +
                         std::to_string(a.master_side->dropped) + " entries (ring full)");
  }
  return a;
}

std::string delays_to_json(const std::vector<RunAnalysis>& runs) {
  std::string out = "{\"runs\": [";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunAnalysis& a = runs[i];
    const auto path = [](const Recording* r) { return r ? json_string(r->path) : "null"; };
    out += (i > 0 ? ",\n" : "\n");
    out += "{\"controller\": " + json_string(a.controller) +
           ", \"slave_recording\": " + path(a.recordings.slave) +
           ", \"master_recording\": " + path(a.recordings.master) +
           ", \"time_origin_ns\": " + (a.origin ? std::to_string(a.origin->stamp_ns) : "null") +
           ", \"time_origin\": " + (a.origin ? json_string(a.origin->source) : "null") +
           ", \"forward_delay_ms\": " + delay_json(a.forward_delay) +
           ", \"backward_delay_ms\": " + delay_json(a.backward_delay) +
           ", \"round_trip_ms\": " + delay_json(a.round_trip) +
           ", \"slave\": " + side_json(a.slave_side, true) +
           ", \"master\": " + side_json(a.master_side, false) + "}";
  }
  return out + "\n]}\n";
}

}  // namespace ffteleop
