// The view's DDS side (docs/view.md "Channels"): participants on the
// master-side domain and, with a slave-side domain, on that one too; on each a
// command and a state reader (profiles ffteleop_view_command_reader /
// ffteleop_view_state_reader: best effort, volatile, no deadline). Event
// driven: on Fast DDS's receive thread each reader's callback takes what
// arrived, serializes each sample to its idl/recording.proto message and
// publishes it (log time = the sample's stamp_ns), plus its /link delay when
// it crossed the link. On the master-side (or only) domain also a reader of
// ffteleop/netem_stats (netem's profile: reliable, transient local) for
// /netem/stats. publish() never blocks, so neither does the callback.
// Read-only: the view creates no writer.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/edge/dds/network_options.hpp"
#include "view/server/foxglove_server.hpp"

namespace ffteleop::view {

struct SourceOptions {
  int domain = 0;                   // master side, or the only domain
  std::optional<int> slave_domain;  // set: two domains
  std::string dds_profiles;         // empty: the default profiles file
  dds::NetworkOptions network;
};

// One channel's counters.
struct ChannelCount {
  ChannelId id = 0;
  std::string topic;
  std::uint64_t received = 0;   // DDS samples taken for it (/link: samples that crossed;
                                // /batch: samples put in a batch)
  std::uint64_t published = 0;  // messages handed to the server (/batch: batches)
  std::uint64_t rejected = 0;   // of received, with an enum out of range (still published)
  std::int32_t matched = 0;     // remote writers matched now (stream channels)
};

class DdsSources {
 public:
  // Joins the domain(s) and starts reading at once; publishes on `server`,
  // which must outlive this object. Throws dds::DdsError.
  DdsSources(const SourceOptions& options, FoxgloveServer& server);
  ~DdsSources();
  DdsSources(const DdsSources&) = delete;
  DdsSources& operator=(const DdsSources&) = delete;

  // After this returns no callback publishes any more (the readers live on
  // until destruction).
  void stop();

  // Publishes /batch: what arrived since the last call, if anything. Called
  // every kBatchPeriodMs by the server's thread.
  void flush_batch();
  static constexpr int kBatchPeriodMs = 20;

  std::vector<ChannelCount> counts() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffteleop::view
