// file_descriptor_set(): the schema data of MCAP's and Foxglove's "protobuf"
// encoding (docs/view.md "Export").
#include "common/edge/record/proto_schema.hpp"

#include <google/protobuf/api.pb.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>
#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>

#include "idl/recording.pb.h"

namespace ffteleop {
namespace {

google::protobuf::FileDescriptorSet parse_set(const std::string& bytes) {
  google::protobuf::FileDescriptorSet set;
  EXPECT_TRUE(set.ParseFromString(bytes));
  return set;
}

// Builds a pool from the set in its order: BuildFile fails if a file comes
// before one it imports, or twice.
void expect_builds_in_order(const google::protobuf::FileDescriptorSet& set,
                            google::protobuf::DescriptorPool& pool) {
  std::set<std::string> names;
  for (const auto& file : set.file()) {
    EXPECT_TRUE(names.insert(file.name()).second) << file.name() << " twice";
    EXPECT_NE(pool.BuildFile(file), nullptr) << file.name() << " before its imports";
  }
}

TEST(ProtoSchema, RecordingMessageRoundTripsThroughAPool) {
  const auto set = parse_set(file_descriptor_set(*record::CommandReceived::descriptor()));
  ASSERT_EQ(set.file_size(), 1);  // idl/recording.proto imports nothing
  EXPECT_EQ(set.file(0).package(), "ffteleop.record");
  google::protobuf::DescriptorPool pool;
  expect_builds_in_order(set, pool);
  const auto* found = pool.FindMessageTypeByName("ffteleop.record.CommandReceived");
  ASSERT_NE(found, nullptr);
  ASSERT_NE(found->FindFieldByName("reception_stamp_ns"), nullptr);
  EXPECT_EQ(found->FindFieldByName("command")->message_type()->full_name(),
            "ffteleop.record.ForceCommand");

  // A message serialized by the generated class parses with the pool's type.
  record::CommandReceived original;
  original.mutable_command()->set_seq(42);
  original.mutable_command()->set_force_n(-1.25);
  original.set_reception_stamp_ns(1'700'000'000'123'456'789);
  original.set_reject_reason(record::REJECT_STALE_STAMP);
  google::protobuf::DynamicMessageFactory factory(&pool);
  std::unique_ptr<google::protobuf::Message> parsed(factory.GetPrototype(found)->New());
  ASSERT_TRUE(parsed->ParseFromString(original.SerializeAsString()));
  EXPECT_EQ(parsed->ShortDebugString(), original.ShortDebugString());
}

TEST(ProtoSchema, DependenciesComeFirstEachOnce) {
  // google/protobuf/api.proto imports source_context.proto and type.proto, and
  // type.proto imports source_context.proto (and any.proto) again.
  const auto set = parse_set(file_descriptor_set(*google::protobuf::Api::descriptor()));
  ASSERT_GE(set.file_size(), 3);
  EXPECT_EQ(set.file(set.file_size() - 1).name(), "google/protobuf/api.proto");
  google::protobuf::DescriptorPool pool;
  expect_builds_in_order(set, pool);
  EXPECT_NE(pool.FindMessageTypeByName("google.protobuf.Api"), nullptr);
  EXPECT_NE(pool.FindMessageTypeByName("google.protobuf.SourceContext"), nullptr);
}

TEST(ProtoSchema, Deterministic) {
  EXPECT_EQ(file_descriptor_set(*record::SlaveStep::descriptor()),
            file_descriptor_set(*record::SlaveStep::descriptor()));
}

}  // namespace
}  // namespace ffteleop
