// Protobuf schemas as MCAP and the Foxglove WebSocket protocol carry them
// (docs/view.md "Channels", "Export"): schema encoding "protobuf", the schema
// data a serialized google.protobuf.FileDescriptorSet.
#pragma once

#include <string>

namespace google::protobuf {
class Descriptor;
}

namespace ffteleop {

// The serialized google.protobuf.FileDescriptorSet holding the .proto file
// that defines `message` and every file it imports, transitively: each file
// once, a file's dependencies before the file itself (so a reader can add
// them to a DescriptorPool in order). Deterministic for a given build.
std::string file_descriptor_set(const google::protobuf::Descriptor& message);

}  // namespace ffteleop
