#include "view/dds_sources.hpp"

#include <array>
#include <atomic>
#include <mutex>
#include <span>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "common/edge/record/record_codec.hpp"
#include "idl/recording.pb.h"
#include "idl/view.pb.h"
#include "view/channels.hpp"
#include "view/link_delay.hpp"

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

  explicit Shared(FoxgloveServer& s) : server(s) {}

  void publish_link(const LinkDelay& delay) {
    // Caller holds link_mutex and filled `link`.
    delay.SerializeToString(&link_bytes);
    link_count.received.fetch_add(1, std::memory_order_relaxed);
    server.publish(channel_id::kLink, static_cast<std::uint64_t>(delay.stamp_ns()), link_bytes);
    link_count.published.fetch_add(1, std::memory_order_relaxed);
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

template <typename Sample, typename Reader, typename Scratch, typename Message>
class StreamSource {
 public:
  StreamSource(Side side, Stream stream, int domain, Shared& shared)
      : channel_(stream_channel(side, stream)),
        topic_(stream_topic(side, stream)),
        domain_(domain),
        crosses_(crosses_link(side, stream)),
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
    if (!crosses_) return;
    const std::lock_guard<std::mutex> lock(shared_.link_mutex);
    fill_link_delay(r.sample, r.reception_stamp_ns, domain_, shared_.link);
    shared_.publish_link(shared_.link);
  }

  ChannelId channel_;
  std::string topic_;
  int domain_;
  bool crosses_;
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

constexpr const char* kCommandProfile = "ffteleop_view_command_reader";
constexpr const char* kStateProfile = "ffteleop_view_state_reader";

}  // namespace

struct DdsSources::Impl {
  struct Domain {
    std::unique_ptr<CommandSource> commands;
    std::unique_ptr<StateSource> states;
    std::unique_ptr<dds::Participant> participant;
  };

  explicit Impl(FoxgloveServer& server) : shared(server) {}

  ~Impl() {
    stop();
    // Readers first, then the participants (which would outlive them anyway).
    for (auto& d : domains) {
      d.commands->close();
      d.states->close();
    }
    domains.clear();
  }

  void stop() {
    shared.stopped.store(true);
    for (auto& d : domains) {
      d.commands->barrier();
      d.states->barrier();
    }
  }

  void add(Side side, int domain, const SourceOptions& options, const std::string& name) {
    Domain d;
    d.commands = std::make_unique<CommandSource>(side, Stream::kCommand, domain, shared);
    d.states = std::make_unique<StateSource>(side, Stream::kState, domain, shared);
    d.participant = std::make_unique<dds::Participant>(
        dds::ParticipantOptions{domain, options.dds_profiles, "", name, options.network});
    d.commands->open(*d.participant, kCommandProfile);
    d.states->open(*d.participant, kStateProfile);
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

std::vector<ChannelCount> DdsSources::counts() const {
  std::vector<ChannelCount> out;
  for (const auto& d : impl_->domains) {
    out.push_back(d.commands->count());
    out.push_back(d.states->count());
  }
  const Counter& link = impl_->shared.link_count;
  out.push_back({channel_id::kLink, std::string(kLinkTopic), link.received.load(),
                 link.published.load(), 0, 0});
  return out;
}

}  // namespace ffteleop::view
