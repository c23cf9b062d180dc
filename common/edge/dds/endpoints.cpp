#include "common/edge/dds/endpoints.hpp"

#include <atomic>
#include <condition_variable>
#include <ctime>
#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <mutex>

#include "common/edge/dds/conversions.hpp"
#include "common/edge/dds/participant_core.hpp"

namespace ffteleop::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

static_assert(std::atomic<std::uint64_t>::is_always_lock_free &&
                  std::atomic<std::int32_t>::is_always_lock_free,
              "status() must be lock-free for the real-time loop");

std::string where(const detail::ParticipantCore& core, const std::string& kind,
                  const std::string& profile) {
  return "DDS profiles " + core.profiles_file + ": " + kind + " profile '" + profile + "'";
}

std::int64_t realtime_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// A sample whose enum has no core value: every other field converted exactly
// (from_wire() of a copy with the enum replaced by a valid one), the enum set
// to a safe stand-in. Returns the value received.
std::int64_t from_wire_with_bad_enum(const ffteleop::msg::ForceCommand& in, ForceCommand& out) {
  ffteleop::msg::ForceCommand copy = in;
  copy.phase(ffteleop::msg::MOVE);
  (void)from_wire(copy, out);
  out.phase = OperatorPhase::kMove;
  return static_cast<std::int64_t>(in.phase());
}

std::int64_t from_wire_with_bad_enum(const ffteleop::msg::SlaveState& in, SlaveState& out) {
  ffteleop::msg::SlaveState copy = in;
  copy.status(ffteleop::msg::FAULT);
  (void)from_wire(copy, out);
  out.status = SlaveStatus::kFault;  // what a reader must assume of a slave it cannot read
  return static_cast<std::int64_t>(in.status());
}

// OperatorForce has no enum: from_wire() never fails, so this is never called.
std::int64_t from_wire_with_bad_enum(const ffteleop::msg::OperatorForce& in,
                                     OperatorForceSample& out) {
  (void)from_wire(in, out);
  return 0;
}

std::int64_t from_wire_with_bad_enum(const ffteleop::msg::NetemStats& in, NetemStatsSample& out) {
  ffteleop::msg::NetemStats copy = in;
  copy.direction(ffteleop::msg::FORWARD);
  (void)from_wire(copy, out);
  out.direction = NetemDirection::kForward;
  return static_cast<std::int64_t>(in.direction());
}

// Fast DDS marks an unknown time as c_TimeInvalid (negative seconds) or zero.
std::int64_t stamp_ns(const eprosima::fastrtps::rtps::Time_t& t) {
  if (t.seconds() < 0 || t == eprosima::fastrtps::rtps::c_RTPSTimeZero) return 0;
  return t.to_ns();
}

// Written by Fast DDS's listener threads, read by the polling thread. Relaxed
// atomics: each counter is independent and only needs to be eventually seen.
struct Counters {
  std::atomic<std::uint64_t> deadline_missed_total{0};
  std::atomic<std::uint64_t> liveliness_lost_total{0};
  std::atomic<std::int32_t> alive_writers{0};
  std::atomic<std::int32_t> matched{0};
  std::atomic<std::uint64_t> rejected_total{0};
  // Only for wait_for_match(), off the real-time path.
  mutable std::mutex match_mutex;
  mutable std::condition_variable match_changed;

  void set_matched(std::int32_t count) {
    {
      std::lock_guard lock(match_mutex);
      matched.store(count, std::memory_order_relaxed);
    }
    match_changed.notify_all();
  }

  bool wait_for_match(std::chrono::milliseconds timeout) const {
    std::unique_lock lock(match_mutex);
    return match_changed.wait_for(lock, timeout,
                                  [this] { return matched.load(std::memory_order_relaxed) >= 1; });
  }

  EndpointStatus snapshot() const {
    EndpointStatus s;
    s.deadline_missed_total = deadline_missed_total.load(std::memory_order_relaxed);
    s.liveliness_lost_total = liveliness_lost_total.load(std::memory_order_relaxed);
    s.alive_writers = alive_writers.load(std::memory_order_relaxed);
    s.matched = matched.load(std::memory_order_relaxed);
    s.rejected_total = rejected_total.load(std::memory_order_relaxed);
    return s;
  }
};

class WriterListener final : public fdds::DataWriterListener {
 public:
  explicit WriterListener(Counters& counters) : counters_(counters) {}

  void on_publication_matched(fdds::DataWriter*,
                              const fdds::PublicationMatchedStatus& info) override {
    counters_.set_matched(info.current_count);
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& status) override {
    counters_.deadline_missed_total.store(status.total_count, std::memory_order_relaxed);
  }
  void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& status) override {
    counters_.liveliness_lost_total.store(status.total_count, std::memory_order_relaxed);
  }

  // Only the statuses above: no data or QoS callbacks reach this listener.
  static fdds::StatusMask mask() {
    return fdds::StatusMask::publication_matched()
           << fdds::StatusMask::offered_deadline_missed() << fdds::StatusMask::liveliness_lost();
  }

 private:
  Counters& counters_;
};

class ReaderListener final : public fdds::DataReaderListener {
 public:
  ReaderListener(Counters& counters, DataAvailable on_data)
      : counters_(counters), on_data_(std::move(on_data)) {}

  void on_data_available(fdds::DataReader*) override {
    if (on_data_) on_data_();
  }

  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& info) override {
    counters_.set_matched(info.current_count);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& status) override {
    counters_.deadline_missed_total.store(status.total_count, std::memory_order_relaxed);
  }
  void on_liveliness_changed(fdds::DataReader*,
                             const fdds::LivelinessChangedStatus& status) override {
    counters_.alive_writers.store(status.alive_count, std::memory_order_relaxed);
    if (status.alive_count_change < 0) {
      counters_.liveliness_lost_total.fetch_add(
          static_cast<std::uint64_t>(-status.alive_count_change), std::memory_order_relaxed);
    }
  }

  // data_available only when asked for: a real-time loop polls take()
  // instead, so Fast DDS's receive thread never runs our code per sample.
  fdds::StatusMask mask() const {
    fdds::StatusMask m = fdds::StatusMask::subscription_matched()
                         << fdds::StatusMask::requested_deadline_missed()
                         << fdds::StatusMask::liveliness_changed();
    if (on_data_) m << fdds::StatusMask::data_available();
    return m;
  }

 private:
  Counters& counters_;
  DataAvailable on_data_;
};

// One DataWriter on one topic, with its listener. Members are destroyed in
// reverse order: the DataWriter is deleted first (in the destructor body),
// then the listener it used, then our share of the participant.
class WriterBase {
 public:
  WriterBase(const std::shared_ptr<detail::ParticipantCore>& core, fdds::Topic* topic,
             const std::string& profile)
      : core_(core) {
    fdds::DataWriterQos qos;
    if (core_->publisher->get_datawriter_qos_from_profile(profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw DdsError(where(*core_, "no data_writer", profile));
    }
    writer_ = core_->publisher->create_datawriter(topic, qos, &listener_, WriterListener::mask());
    if (writer_ == nullptr) {
      throw DdsError(where(*core_, "data_writer", profile) + " on " + topic->get_name() +
                     ": refused by Fast DDS (see Fast DDS's log)");
    }
  }
  ~WriterBase() { core_->publisher->delete_datawriter(writer_); }
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  bool write(void* wire_sample) { return writer_->write(wire_sample); }
  const Counters& counters() const { return counters_; }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
  Counters counters_;
  WriterListener listener_{counters_};
  fdds::DataWriter* writer_ = nullptr;
};

class ReaderBase {
 public:
  ReaderBase(const std::shared_ptr<detail::ParticipantCore>& core, fdds::Topic* topic,
             const std::string& profile, DataAvailable on_data)
      : core_(core), listener_(counters_, std::move(on_data)) {
    fdds::DataReaderQos qos;
    if (core_->subscriber->get_datareader_qos_from_profile(profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      throw DdsError(where(*core_, "no data_reader", profile));
    }
    reader_ = core_->subscriber->create_datareader(topic, qos, &listener_, listener_.mask());
    if (reader_ == nullptr) {
      throw DdsError(where(*core_, "data_reader", profile) + " on " + topic->get_name() +
                     ": refused by Fast DDS (see Fast DDS's log)");
    }
  }
  ~ReaderBase() { core_->subscriber->delete_datareader(reader_); }
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  // Moves `wire` through every sample available now into `out`. Wire is the
  // IDL type, Core its plain struct; `wire` is reused so that nothing is
  // allocated per call.
  template <typename Core, typename Wire>
  std::size_t take(Wire& wire, std::span<Received<Core>> out) {
    std::size_t n = 0;
    fdds::SampleInfo info;
    while (n < out.size() && reader_->take_next_sample(&wire, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // an instance-state change, not a sample
      Received<Core>& slot = out[n];
      slot.wire_valid = from_wire(wire, slot.sample);
      slot.wire_enum = 0;
      if (!slot.wire_valid) {
        // Delivered, not dropped, so that the caller records it as rejected.
        slot.wire_enum = from_wire_with_bad_enum(wire, slot.sample);
        counters_.rejected_total.fetch_add(1, std::memory_order_relaxed);
      }
      slot.source_stamp_ns = stamp_ns(info.source_timestamp);
      slot.reception_stamp_ns = stamp_ns(info.reception_timestamp);
      if (slot.reception_stamp_ns == 0) slot.reception_stamp_ns = realtime_now_ns();
      ++n;
    }
    return n;
  }
  const Counters& counters() const { return counters_; }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
  Counters counters_;
  ReaderListener listener_;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace

struct CommandWriter::Impl {
  WriterBase base;
  ffteleop::msg::ForceCommand wire;
};
struct StateWriter::Impl {
  WriterBase base;
  ffteleop::msg::SlaveState wire;
};
struct CommandReader::Impl {
  ReaderBase base;
  ffteleop::msg::ForceCommand wire;
};
struct StateReader::Impl {
  ReaderBase base;
  ffteleop::msg::SlaveState wire;
};
struct OperatorForceWriter::Impl {
  WriterBase base;
  ffteleop::msg::OperatorForce wire;
};
struct OperatorForceReader::Impl {
  ReaderBase base;
  ffteleop::msg::OperatorForce wire;
};
struct NetemStatsWriter::Impl {
  WriterBase base;
  ffteleop::msg::NetemStats wire;
};
struct NetemStatsReader::Impl {
  ReaderBase base;
  ffteleop::msg::NetemStats wire;
};

CommandWriter::CommandWriter(Participant& participant, const std::string& profile)
    : impl_(new Impl{{participant.core(), participant.core()->command_topic, profile}, {}}) {}
CommandWriter::~CommandWriter() = default;
bool CommandWriter::write(const ForceCommand& sample) {
  to_wire(sample, impl_->wire);
  return impl_->base.write(&impl_->wire);
}
EndpointStatus CommandWriter::status() const { return impl_->base.counters().snapshot(); }
bool CommandWriter::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

StateWriter::StateWriter(Participant& participant, const std::string& profile)
    : impl_(new Impl{{participant.core(), participant.core()->state_topic, profile}, {}}) {}
StateWriter::~StateWriter() = default;
bool StateWriter::write(const SlaveState& sample) {
  to_wire(sample, impl_->wire);
  return impl_->base.write(&impl_->wire);
}
EndpointStatus StateWriter::status() const { return impl_->base.counters().snapshot(); }
bool StateWriter::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

CommandReader::CommandReader(Participant& participant, const std::string& profile,
                             DataAvailable on_data)
    : impl_(new Impl{
          {participant.core(), participant.core()->command_topic, profile, std::move(on_data)},
          {}}) {}
CommandReader::~CommandReader() = default;
std::size_t CommandReader::take(std::span<Received<ForceCommand>> out) {
  return impl_->base.take<ForceCommand>(impl_->wire, out);
}
EndpointStatus CommandReader::status() const { return impl_->base.counters().snapshot(); }
bool CommandReader::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

StateReader::StateReader(Participant& participant, const std::string& profile,
                         DataAvailable on_data)
    : impl_(new Impl{
          {participant.core(), participant.core()->state_topic, profile, std::move(on_data)}, {}}) {
}
StateReader::~StateReader() = default;
std::size_t StateReader::take(std::span<Received<SlaveState>> out) {
  return impl_->base.take<SlaveState>(impl_->wire, out);
}
EndpointStatus StateReader::status() const { return impl_->base.counters().snapshot(); }
bool StateReader::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

OperatorForceWriter::OperatorForceWriter(Participant& participant, const std::string& profile)
    : impl_(new Impl{
          {participant.core(), detail::operator_force_topic(*participant.core()), profile}, {}}) {}
OperatorForceWriter::~OperatorForceWriter() = default;
bool OperatorForceWriter::write(const OperatorForceSample& sample) {
  to_wire(sample, impl_->wire);
  return impl_->base.write(&impl_->wire);
}
EndpointStatus OperatorForceWriter::status() const { return impl_->base.counters().snapshot(); }
bool OperatorForceWriter::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

OperatorForceReader::OperatorForceReader(Participant& participant, const std::string& profile,
                                         DataAvailable on_data)
    : impl_(new Impl{{participant.core(), detail::operator_force_topic(*participant.core()),
                      profile, std::move(on_data)},
                     {}}) {}
OperatorForceReader::~OperatorForceReader() = default;
std::size_t OperatorForceReader::take(std::span<Received<OperatorForceSample>> out) {
  return impl_->base.take<OperatorForceSample>(impl_->wire, out);
}
EndpointStatus OperatorForceReader::status() const { return impl_->base.counters().snapshot(); }
bool OperatorForceReader::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

NetemStatsWriter::NetemStatsWriter(Participant& participant, const std::string& profile)
    : impl_(new Impl{{participant.core(), detail::netem_stats_topic(*participant.core()), profile},
                     {}}) {}
NetemStatsWriter::~NetemStatsWriter() = default;
bool NetemStatsWriter::write(const NetemStatsSample& sample) {
  to_wire(sample, impl_->wire);
  return impl_->base.write(&impl_->wire);
}
EndpointStatus NetemStatsWriter::status() const { return impl_->base.counters().snapshot(); }
bool NetemStatsWriter::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

NetemStatsReader::NetemStatsReader(Participant& participant, const std::string& profile,
                                   DataAvailable on_data)
    : impl_(new Impl{{participant.core(), detail::netem_stats_topic(*participant.core()), profile,
                      std::move(on_data)},
                     {}}) {}
NetemStatsReader::~NetemStatsReader() = default;
std::size_t NetemStatsReader::take(std::span<Received<NetemStatsSample>> out) {
  return impl_->base.take<NetemStatsSample>(impl_->wire, out);
}
EndpointStatus NetemStatsReader::status() const { return impl_->base.counters().snapshot(); }
bool NetemStatsReader::wait_for_match(std::chrono::milliseconds timeout) const {
  return impl_->base.counters().wait_for_match(timeout);
}

}  // namespace ffteleop::dds
