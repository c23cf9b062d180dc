// Writers and readers of the ffteleop streams (docs/interfaces.md):
//   ffteleop/command         ForceCommand   master -> slave
//   ffteleop/state           SlaveState     slave -> master
//   ffteleop/operator_force  OperatorForce  haptic device driver -> master
//                                           (docs/operator-sources.md)
//   ffteleop/netem_stats     NetemStats     ffteleop-netem -> viewers (1 Hz)
// QoS comes from the named XML profile. Made for a real-time loop that polls
// once per period: no data listener and no locks on the polling path. Fast DDS
// status listeners only update atomic counters, read by status().
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "common/core/model/external_device_source.hpp"
#include "common/core/model/samples.hpp"
#include "common/edge/dds/netem_stats_sample.hpp"
#include "common/edge/dds/participant.hpp"

namespace ffteleop::dds {

struct EndpointStatus {
  // Writer: offered deadline misses; reader: requested deadline misses. Fast
  // DDS counts a deadline only after a first sample (cover "never" yourself).
  std::uint64_t deadline_missed_total = 0;
  // Writer: liveliness lost. Reader: how often a matched writer stopped being
  // alive (alive_count went down), e.g. its process was killed.
  std::uint64_t liveliness_lost_total = 0;
  // Reader only: writers currently alive.
  std::int32_t alive_writers = 0;
  // Currently matched remote endpoints. After a kill -9 it stays up until the
  // participant lease of the profile expires (seconds), unlike alive_writers.
  std::int32_t matched = 0;
  // Reader only: samples taken that had no exact core value (an enum out of
  // range, from a foreign or newer writer), delivered with wire_valid false.
  std::uint64_t rejected_total = 0;
};

template <typename Sample>
struct Received {
  Sample sample;
  std::int64_t source_stamp_ns = 0;     // writer's CLOCK_REALTIME per DDS, 0 if unknown
  std::int64_t reception_stamp_ns = 0;  // DDS reception time, else CLOCK_REALTIME at take()
  // False when the sample's enum (ForceCommand::phase, SlaveState::status,
  // NetemStatsSample::direction)
  // carries a value the IDL does not define. Every numeric field is then
  // still converted exactly, but the enum is set to a safe stand-in
  // (OperatorPhase::kMove, SlaveStatus::kFault, NetemDirection::kForward)
  // and wire_enum holds the value
  // received. The caller must not act on such a sample: it records it as
  // rejected (RejectReason::kBadEnum) and skips the validator.
  bool wire_valid = true;
  std::int64_t wire_enum = 0;  // the enum's value on the wire when !wire_valid, else 0
};

// Called on a Fast DDS thread when samples arrive, for event-driven readers
// (the netem relay). Must not block; take() may then be called from any one
// thread at a time.
using DataAvailable = std::function<void()>;

// The classes below share one behaviour:
// - The constructor throws DdsError (naming the profile file and profile) when
//   the profile is missing or Fast DDS refuses the endpoint.
// - write() converts and sends at once on the caller's thread; with
//   BEST_EFFORT it never waits for a reader. False on a DDS error.
// - take() moves every sample available now into `out`, oldest first, up to
//   out.size(), and returns how many. Never blocks; no allocation per call.
//   A sample whose enum is out of range is delivered too, flagged
//   (Received::wire_valid false) and counted in status().rejected_total.
// - wait_for_match() blocks the caller (not for the real-time loop) until at
//   least one remote endpoint matches, or the timeout; true if matched.
// - status() may be called from any thread, lock-free.

class CommandWriter {
 public:
  explicit CommandWriter(Participant& participant,
                         const std::string& profile = "ffteleop_command_writer");
  ~CommandWriter();
  CommandWriter(const CommandWriter&) = delete;
  CommandWriter& operator=(const CommandWriter&) = delete;

  bool write(const ForceCommand& sample);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class CommandReader {
 public:
  explicit CommandReader(Participant& participant,
                         const std::string& profile = "ffteleop_command_reader",
                         DataAvailable on_data = {});
  ~CommandReader();
  CommandReader(const CommandReader&) = delete;
  CommandReader& operator=(const CommandReader&) = delete;

  std::size_t take(std::span<Received<ForceCommand>> out);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class StateWriter {
 public:
  explicit StateWriter(Participant& participant,
                       const std::string& profile = "ffteleop_state_writer");
  ~StateWriter();
  StateWriter(const StateWriter&) = delete;
  StateWriter& operator=(const StateWriter&) = delete;

  bool write(const SlaveState& sample);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class StateReader {
 public:
  explicit StateReader(Participant& participant,
                       const std::string& profile = "ffteleop_state_reader",
                       DataAvailable on_data = {});
  ~StateReader();
  StateReader(const StateReader&) = delete;
  StateReader& operator=(const StateReader&) = delete;

  std::size_t take(std::span<Received<SlaveState>> out);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ffteleop/operator_force. The topic is created on the participant when the
// first of these is (a master that reads no device needs no grant for it).
class OperatorForceWriter {
 public:
  explicit OperatorForceWriter(Participant& participant,
                               const std::string& profile = "ffteleop_operator_force_writer");
  ~OperatorForceWriter();
  OperatorForceWriter(const OperatorForceWriter&) = delete;
  OperatorForceWriter& operator=(const OperatorForceWriter&) = delete;

  bool write(const OperatorForceSample& sample);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class OperatorForceReader {
 public:
  explicit OperatorForceReader(Participant& participant,
                               const std::string& profile = "ffteleop_operator_force_reader",
                               DataAvailable on_data = {});
  ~OperatorForceReader();
  OperatorForceReader(const OperatorForceReader&) = delete;
  OperatorForceReader& operator=(const OperatorForceReader&) = delete;

  std::size_t take(std::span<Received<OperatorForceSample>> out);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ffteleop/netem_stats (idl/ffteleop.idl, NetemStats): telemetry, RELIABLE
// and TRANSIENT_LOCAL in the default profiles, so that a reader joining late
// gets the writer's last samples (one per direction). The topic is created on
// the participant when the first of these is, as for ffteleop/operator_force.
// write() is not for a 1 kHz loop: it allocates (5 per write measured,
// tests/dds/no_alloc_dds_test.cpp), and a reliable writer may wait for its
// history (never longer than the profile's max_blocking_time).
class NetemStatsWriter {
 public:
  explicit NetemStatsWriter(Participant& participant,
                            const std::string& profile = "ffteleop_netem_stats_writer");
  ~NetemStatsWriter();
  NetemStatsWriter(const NetemStatsWriter&) = delete;
  NetemStatsWriter& operator=(const NetemStatsWriter&) = delete;

  bool write(const NetemStatsSample& sample);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class NetemStatsReader {
 public:
  explicit NetemStatsReader(Participant& participant,
                            const std::string& profile = "ffteleop_netem_stats_reader",
                            DataAvailable on_data = {});
  ~NetemStatsReader();
  NetemStatsReader(const NetemStatsReader&) = delete;
  NetemStatsReader& operator=(const NetemStatsReader&) = delete;

  std::size_t take(std::span<Received<NetemStatsSample>> out);
  EndpointStatus status() const;
  bool wait_for_match(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffteleop::dds
