#include "view/dds_sources.hpp"

#include <array>
#include <atomic>
#include <iostream>
#include <mutex>
#include <span>
#include <type_traits>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "common/edge/record/record_codec.hpp"
#include "idl/recording.pb.h"
#include "idl/view.pb.h"
#include "view/batch_builder.hpp"
#include "view/channels.hpp"
#include "view/link_delay.hpp"
#include "view/netem_stats.hpp"

namespace ffteleop::view {

namespace {

struct Counter {
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> rejected{0};
};

// What a reader's callback needs besides its own stream.
struct Shared {
  FoxgloveServer& server;
  std::atomic<bool> stopped{false};
  // The /link channel is fed by two readers at once: its own lock.
  std::mutex link_mutex;
  LinkDelay link;
  std::string link_bytes;
  Counter link_count;

  // /batch: appended to by the readers, taken by flush_batch() on the
  // server's thread.
  std::mutex batch_mutex;
  BatchBuilder batch;
  std::string batch_bytes;  // flush_batch()'s only
  Counter batch_count;      // received: samples appended; published: batches

  explicit Shared(FoxgloveServer& s) : server(s) {}

  void publish_link(const LinkDelay& delay) {
    // Caller holds link_mutex and filled `link`.
    delay.SerializeToString(&link_bytes);
    link_count.received.fetch_add(1, std::memory_order_relaxed);
    server.publish(channel_id::kLink, static_cast<std::uint64_t>(delay.stamp_ns()), link_bytes);
    link_count.published.fetch_add(1, std::memory_order_relaxed);
    append_to_batch(BatchBuilder::kLink, link_bytes, delay.stamp_ns());
  }

  void append_to_batch(BatchBuilder::Field field, std::string_view bytes, std::int64_t stamp_ns) {
    const std::lock_guard<std::mutex> lock(batch_mutex);
    if (batch.append(field, bytes, stamp_ns)) {
      batch_count.received.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void flush_batch() {
    std::int64_t stamp_ns = 0;
    {
      const std::lock_guard<std::mutex> lock(batch_mutex);
      stamp_ns = batch.newest_stamp_ns();
      if (!batch.take(batch_bytes)) return;
    }
    if (stopped.load()) return;
    server.publish(channel_id::kBatch, static_cast<std::uint64_t>(stamp_ns), batch_bytes);
    batch_count.published.fetch_add(1, std::memory_order_relaxed);
  }
};

// The proto message of a core sample (through the recording codec's own
// conversion, so that the view's messages are the recordings' exactly). A
// sample with an enum out of range keeps the value seen on the wire.
void to_message(const dds::Received<ForceCommand>& r, record::CommandSent& scratch,
                record::ForceCommand*& out) {
  record_codec::to_proto(SentCommandEntry{r.sample, 0}, scratch);
  out = scratch.mutable_command();
  if (!r.wire_valid) out->set_phase(static_cast<record::OperatorPhase>(r.wire_enum));
}
void to_message(const dds::Received<SlaveState>& r, record::StateSent& scratch,
                record::SlaveState*& out) {
  record_codec::to_proto(SentStateEntry{r.sample}, scratch);
  out = scratch.mutable_state();
  if (!r.wire_valid) out->set_status(static_cast<record::SlaveStatus>(r.wire_enum));
}

void to_message(const dds::Received<dds::NetemStatsSample>& r, NetemStats& scratch,
                NetemStats*& out) {
  to_proto(r.sample, r.wire_valid, scratch);
  out = &scratch;
}

template <typename Sample, typename Reader, typename Scratch, typename Message>
class StreamSource {
 public:
  // `crosses`: each sample's delay goes to /link too. `batch_field`: each
  // sample goes into /batch's field too (0: not).
  StreamSource(ChannelId channel, std::string topic, int domain, bool crosses, Shared& shared,
               std::uint32_t batch_field = 0)
      : channel_(channel),
        topic_(std::move(topic)),
        domain_(domain),
        crosses_(crosses),
        batch_field_(batch_field),
        shared_(shared) {}

  void open(dds::Participant& participant, const std::string& profile) {
    auto reader = std::make_unique<Reader>(participant, profile, [this] { on_data(); });
    const std::lock_guard<std::mutex> lock(mutex_);
    reader_ = std::move(reader);
  }

  void close() {
    std::unique_ptr<Reader> reader;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      reader = std::move(reader_);
    }
    // Deleted outside the lock: a callback waiting for it then finds no reader.
  }

  // Waits for a callback running now (after Shared::stopped is set: the
  // next ones publish nothing).
  void barrier() const { const std::lock_guard<std::mutex> lock(mutex_); }

  ChannelCount count() const {
    ChannelCount c{
        channel_, topic_, count_.received.load(), count_.published.load(), count_.rejected.load(),
        0};
    const std::lock_guard<std::mutex> lock(mutex_);
    if (reader_) c.matched = reader_->status().matched;
    return c;
  }

 private:
  // On a Fast DDS thread.
  void on_data() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!reader_) return;
    std::size_t n;
    while ((n = reader_->take(batch_)) > 0) {
      // Once stopped, taken and dropped.
      if (shared_.stopped.load()) continue;
      for (std::size_t i = 0; i < n; ++i) publish(batch_[i]);
    }
  }

  void publish(const dds::Received<Sample>& r) {
    count_.received.fetch_add(1, std::memory_order_relaxed);
    if (!r.wire_valid) count_.rejected.fetch_add(1, std::memory_order_relaxed);
    Message* message = nullptr;
    to_message(r, scratch_, message);
    message->SerializeToString(&bytes_);
    const auto log_time = static_cast<std::uint64_t>(r.sample.stamp_ns);
    shared_.server.publish(channel_, log_time, bytes_);
    count_.published.fetch_add(1, std::memory_order_relaxed);
    if (batch_field_ != 0) {
      shared_.append_to_batch(static_cast<BatchBuilder::Field>(batch_field_), bytes_,
                              r.sample.stamp_ns);
    }
    if constexpr (!std::is_same_v<Sample, dds::NetemStatsSample>) {
      if (!crosses_) return;
      const std::lock_guard<std::mutex> lock(shared_.link_mutex);
      fill_link_delay(r.sample, r.reception_stamp_ns, domain_, shared_.link);
      shared_.publish_link(shared_.link);
    }
  }

  ChannelId channel_;
  std::string topic_;
  int domain_;
  bool crosses_;
  std::uint32_t batch_field_;
  Shared& shared_;
  mutable std::mutex mutex_;  // the reader, the batch and the scratch messages
  std::unique_ptr<Reader> reader_;
  std::array<dds::Received<Sample>, 16> batch_{};
  Scratch scratch_;
  std::string bytes_;
  Counter count_;
};

using CommandSource =
    StreamSource<ForceCommand, dds::CommandReader, record::CommandSent, record::ForceCommand>;
using StateSource =
    StreamSource<SlaveState, dds::StateReader, record::StateSent, record::SlaveState>;
using NetemStatsSource =
    StreamSource<dds::NetemStatsSample, dds::NetemStatsReader, NetemStats, NetemStats>;

constexpr const char* kCommandProfile = "ffteleop_view_command_reader";
constexpr const char* kStateProfile = "ffteleop_view_state_reader";
// netem's own reader profile (RELIABLE, TRANSIENT_LOCAL): a view started
// after netem gets its last statistics at once.
constexpr const char* kNetemStatsProfile = "ffteleop_netem_stats_reader";

}  // namespace

struct DdsSources::Impl {
  struct Domain {
    std::unique_ptr<CommandSource> commands;
    std::unique_ptr<StateSource> states;
    std::unique_ptr<NetemStatsSource> netem;  // master side (or the only domain) only
    std::unique_ptr<dds::Participant> participant;
  };

  explicit Impl(FoxgloveServer& server) : shared(server) {}

  ~Impl() {
    stop();
    // Readers first, then the participants (which would outlive them anyway).
    for (auto& d : domains) {
      d.commands->close();
      d.states->close();
      if (d.netem) d.netem->close();
    }
    domains.clear();
  }

  void stop() {
    shared.stopped.store(true);
    for (auto& d : domains) {
      d.commands->barrier();
      d.states->barrier();
      if (d.netem) d.netem->barrier();
    }
  }

  void add(Side side, int domain, const SourceOptions& options, const std::string& name) {
    Domain d;
    d.commands = std::make_unique<CommandSource>(
        stream_channel(side, Stream::kCommand), stream_topic(side, Stream::kCommand), domain,
        crosses_link(side, Stream::kCommand), shared,
        in_batch(side, Stream::kCommand) ? BatchBuilder::kMasterCommands : 0u);
    d.states = std::make_unique<StateSource>(
        stream_channel(side, Stream::kState), stream_topic(side, Stream::kState), domain,
        crosses_link(side, Stream::kState), shared,
        in_batch(side, Stream::kState) ? BatchBuilder::kSlaveStates : 0u);
    d.participant = std::make_unique<dds::Participant>(
        dds::ParticipantOptions{domain, options.dds_profiles, "", name, options.network});
    d.commands->open(*d.participant, kCommandProfile);
    d.states->open(*d.participant, kStateProfile);
    if (side != Side::kSlave) {
      // ffteleop-netem publishes on the master-side domain. Telemetry: a
      // reader DDS refuses (e.g. permissions without the topic) costs only
      // this channel.
      d.netem = std::make_unique<NetemStatsSource>(
          channel_id::kNetemStats, std::string(kNetemStatsTopic), domain, false, shared);
      try {
        d.netem->open(*d.participant, kNetemStatsProfile);
      } catch (const dds::DdsError& e) {
        std::cerr << "ffteleop-view: warning: " << kNetemStatsTopic << " not shown: " << e.what()
                  << std::endl;
      }
    }
    domains.push_back(std::move(d));
  }

  Shared shared;
  std::vector<Domain> domains;
};

DdsSources::DdsSources(const SourceOptions& options, FoxgloveServer& server)
    : impl_(std::make_unique<Impl>(server)) {
  if (options.slave_domain) {
    impl_->add(Side::kMaster, options.domain, options, "ffteleop-view-master-side");
    impl_->add(Side::kSlave, *options.slave_domain, options, "ffteleop-view-slave-side");
  } else {
    impl_->add(Side::kOnly, options.domain, options, "ffteleop-view");
  }
}

DdsSources::~DdsSources() = default;

void DdsSources::stop() { impl_->stop(); }

void DdsSources::flush_batch() { impl_->shared.flush_batch(); }

std::vector<ChannelCount> DdsSources::counts() const {
  std::vector<ChannelCount> out;
  for (const auto& d : impl_->domains) {
    out.push_back(d.commands->count());
    out.push_back(d.states->count());
  }
  for (const auto& d : impl_->domains) {
    if (d.netem) out.push_back(d.netem->count());
  }
  const Counter& link = impl_->shared.link_count;
  out.push_back({channel_id::kLink, std::string(kLinkTopic), link.received.load(),
                 link.published.load(), 0, 0});
  const Counter& batch = impl_->shared.batch_count;
  out.push_back({channel_id::kBatch, std::string(kBatchTopic), batch.received.load(),
                 batch.published.load(), 0, 0});
  return out;
}

}  // namespace ffteleop::view
