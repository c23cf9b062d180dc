#include "view/channels.hpp"

#include "common/edge/record/proto_schema.hpp"
#include "idl/recording.pb.h"
#include "idl/view.pb.h"

namespace ffteleop::view {

std::string stream_topic(Side side, Stream stream) {
  const char* name = stream == Stream::kCommand ? "command" : "state";
  switch (side) {
    case Side::kMaster:
      return std::string("/master/") + name;
    case Side::kSlave:
      return std::string("/slave/") + name;
    case Side::kOnly:
      break;
  }
  return std::string("/") + name;
}

bool crosses_link(Side side, Stream stream) {
  switch (side) {
    case Side::kMaster:
      return stream == Stream::kState;
    case Side::kSlave:
      return stream == Stream::kCommand;
    case Side::kOnly:
      break;
  }
  return true;
}

bool in_batch(Side side, Stream stream) {
  switch (side) {
    case Side::kMaster:
      return stream == Stream::kCommand;
    case Side::kSlave:
      return stream == Stream::kState;
    case Side::kOnly:
      break;
  }
  return true;
}

ChannelId stream_channel(Side side, Stream stream) {
  const bool command = stream == Stream::kCommand;
  switch (side) {
    case Side::kMaster:
      return command ? channel_id::kMasterCommand : channel_id::kMasterState;
    case Side::kSlave:
      return command ? channel_id::kSlaveCommand : channel_id::kSlaveState;
    case Side::kOnly:
      break;
  }
  return command ? channel_id::kCommand : channel_id::kState;
}

namespace {

ChannelSpec spec(ChannelId id, std::string topic, const google::protobuf::Descriptor& message) {
  return {id,         std::move(topic),
          "protobuf", message.full_name(),
          "protobuf", file_descriptor_set(message)};
}

}  // namespace

std::vector<ChannelSpec> make_channel_specs(bool two_domains) {
  const auto& command = *record::ForceCommand::descriptor();
  const auto& state = *record::SlaveState::descriptor();
  std::vector<ChannelSpec> out;
  const auto add_side = [&](Side side) {
    out.push_back(spec(stream_channel(side, Stream::kCommand), stream_topic(side, Stream::kCommand),
                       command));
    out.push_back(
        spec(stream_channel(side, Stream::kState), stream_topic(side, Stream::kState), state));
  };
  if (two_domains) {
    add_side(Side::kMaster);
    add_side(Side::kSlave);
  } else {
    add_side(Side::kOnly);
  }
  out.push_back(spec(channel_id::kLink, std::string(kLinkTopic), *view::LinkDelay::descriptor()));
  out.push_back(spec(channel_id::kNetemStats, std::string(kNetemStatsTopic),
                     *view::NetemStats::descriptor()));
  out.push_back(spec(channel_id::kBatch, std::string(kBatchTopic), *view::Batch::descriptor()));
  return out;
}

}  // namespace ffteleop::view
