#include "common/edge/record/proto_schema.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <set>
#include <string>

namespace ffteleop {

namespace {

// Depth first: dependencies, then the file (post order), each file once.
void add_file(const google::protobuf::FileDescriptor& file, std::set<std::string>& seen,
              google::protobuf::FileDescriptorSet& out) {
  if (!seen.insert(file.name()).second) return;
  for (int i = 0; i < file.dependency_count(); ++i) add_file(*file.dependency(i), seen, out);
  file.CopyTo(out.add_file());
}

}  // namespace

std::string file_descriptor_set(const google::protobuf::Descriptor& message) {
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> seen;
  add_file(*message.file(), seen, set);
  std::string out;
  set.SerializeToString(&out);
  return out;
}

}  // namespace ffteleop
