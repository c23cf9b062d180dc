// The channels ffteleop-view serves and their topics (docs/view.md
// "Channels"). Pure: names and ids only; the schemas come with
// make_channel_specs().
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "view/server/channel.hpp"

namespace ffteleop::view {

// Where a stream was read: the master-side domain, the slave-side domain
// (ffteleop-netem between them), or the only domain.
enum class Side : unsigned char { kMaster, kSlave, kOnly };
enum class Stream : unsigned char { kCommand, kState };

// "/master/command", "/slave/state", "/command", ...
std::string stream_topic(Side side, Stream stream);

// True when a sample of `stream` read on `side` has crossed the link (so its
// delay is the link's): commands on the slave side, states on the master
// side, everything on the only domain.
bool crosses_link(Side side, Stream stream);

// True when a sample of `stream` read on `side` goes into /batch too: states
// as the slave sent them (slave side), commands as the master sent them
// (master side), everything on the only domain.
bool in_batch(Side side, Stream stream);

inline constexpr std::string_view kLinkTopic = "/link";
inline constexpr std::string_view kNetemStatsTopic = "/netem/stats";
inline constexpr std::string_view kBatchTopic = "/batch";

// The fixed channel ids. With one domain only kOnly* exist, with two only
// kMaster* and kSlave*; kLink, kNetemStats and kBatch always.
namespace channel_id {
inline constexpr ChannelId kMasterCommand = 1;
inline constexpr ChannelId kMasterState = 2;
inline constexpr ChannelId kSlaveCommand = 3;
inline constexpr ChannelId kSlaveState = 4;
inline constexpr ChannelId kCommand = 5;
inline constexpr ChannelId kState = 6;
inline constexpr ChannelId kLink = 7;
inline constexpr ChannelId kNetemStats = 8;
inline constexpr ChannelId kBatch = 9;
inline constexpr std::size_t kMax = 9;  // ids are 1..kMax
}  // namespace channel_id

ChannelId stream_channel(Side side, Stream stream);

// The channels served: with two domains the four per-side streams, with one
// `/command` and `/state`; then `/link`, `/netem/stats` and `/batch`. Each with its
// protobuf schema (a FileDescriptorSet of idl/recording.proto or
// idl/view.proto).
std::vector<ChannelSpec> make_channel_specs(bool two_domains);

}  // namespace ffteleop::view
