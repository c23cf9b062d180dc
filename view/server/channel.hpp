// What ffteleop-view serves: a fixed set of channels, each a stream of
// serialized messages with a schema (docs/view.md, "Channels").
#pragma once

#include <cstdint>
#include <string>

namespace ffteleop::view {

using ChannelId = std::uint32_t;

// One advertised channel of the Foxglove WebSocket protocol. The schema is
// carried raw; the server base64-encodes it for the advertise message.
struct ChannelSpec {
  ChannelId id = 0;             // unique, > 0
  std::string topic;            // e.g. "/slave/state"
  std::string encoding;         // message encoding: "protobuf"
  std::string schema_name;      // fully qualified message name, e.g. "ffteleop.record.SlaveState"
  std::string schema_encoding;  // "protobuf"
  std::string schema;           // a serialized google.protobuf.FileDescriptorSet (bytes)
};

}  // namespace ffteleop::view
