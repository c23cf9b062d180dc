// ffteleop-view's pure logic (docs/view.md "Channels"): topics, channel specs
// and their schemas, /link delays, the command line's checks, the ready line
// and the --stats-json text. No DDS, no server.
#include <google/protobuf/descriptor.pb.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <boost/program_options/errors.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "idl/recording.pb.h"
#include "idl/view.pb.h"
#include "view/batch_builder.hpp"
#include "view/channels.hpp"
#include "view/link_delay.hpp"
#include "view/netem_stats.hpp"
#include "view/stats_json.hpp"
#include "view/view_options.hpp"

namespace ffteleop::view {
namespace {

TEST(ViewChannels, TopicsPerSide) {
  EXPECT_EQ(stream_topic(Side::kMaster, Stream::kCommand), "/master/command");
  EXPECT_EQ(stream_topic(Side::kMaster, Stream::kState), "/master/state");
  EXPECT_EQ(stream_topic(Side::kSlave, Stream::kCommand), "/slave/command");
  EXPECT_EQ(stream_topic(Side::kSlave, Stream::kState), "/slave/state");
  EXPECT_EQ(stream_topic(Side::kOnly, Stream::kCommand), "/command");
  EXPECT_EQ(stream_topic(Side::kOnly, Stream::kState), "/state");
}

TEST(ViewChannels, WhatCrossesTheLink) {
  EXPECT_FALSE(crosses_link(Side::kMaster, Stream::kCommand));  // fresh from the master
  EXPECT_TRUE(crosses_link(Side::kMaster, Stream::kState));     // through netem
  EXPECT_TRUE(crosses_link(Side::kSlave, Stream::kCommand));    // through netem
  EXPECT_FALSE(crosses_link(Side::kSlave, Stream::kState));     // fresh from the slave
  EXPECT_TRUE(crosses_link(Side::kOnly, Stream::kCommand));
  EXPECT_TRUE(crosses_link(Side::kOnly, Stream::kState));
}

TEST(ViewChannels, WhatGoesIntoTheBatch) {
  EXPECT_TRUE(in_batch(Side::kMaster, Stream::kCommand));  // as the master sent it
  EXPECT_FALSE(in_batch(Side::kMaster, Stream::kState));
  EXPECT_FALSE(in_batch(Side::kSlave, Stream::kCommand));
  EXPECT_TRUE(in_batch(Side::kSlave, Stream::kState));  // as the slave sent it
  EXPECT_TRUE(in_batch(Side::kOnly, Stream::kCommand));
  EXPECT_TRUE(in_batch(Side::kOnly, Stream::kState));
}

// The batch, parsed by protobuf itself, holds exactly what was appended, in
// order, and its time is the newest stamp.
TEST(ViewBatch, ParsesAsTheBatchMessageWithEverySampleInOrder) {
  BatchBuilder builder;
  std::vector<record::SlaveState> states(3);
  std::vector<record::ForceCommand> commands(2);
  LinkDelay link;
  link.set_stamp_ns(1'700'000'000'000'000'123);
  link.set_one_way_delay_s(0.1003);
  for (std::size_t i = 0; i < states.size(); ++i) {
    states[i].set_seq(i + 1);
    states[i].set_stamp_ns(1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 1'000'000);
    states[i].set_position_m(0.001 * static_cast<double>(i));
    states[i].set_status(record::STATUS_SAFE_HOLD);
  }
  for (std::size_t i = 0; i < commands.size(); ++i) {
    commands[i].set_seq(10 + i);
    commands[i].set_force_n(-1.5 * static_cast<double>(i));
  }
  EXPECT_TRUE(builder.empty());
  ASSERT_TRUE(builder.append(BatchBuilder::kSlaveStates, states[0].SerializeAsString(),
                             states[0].stamp_ns()));
  ASSERT_TRUE(builder.append(BatchBuilder::kMasterCommands, commands[0].SerializeAsString(), 5));
  ASSERT_TRUE(builder.append(BatchBuilder::kLink, link.SerializeAsString(), link.stamp_ns()));
  ASSERT_TRUE(builder.append(BatchBuilder::kSlaveStates, states[1].SerializeAsString(),
                             states[1].stamp_ns()));
  ASSERT_TRUE(builder.append(BatchBuilder::kMasterCommands, commands[1].SerializeAsString(), 6));
  ASSERT_TRUE(builder.append(BatchBuilder::kSlaveStates, states[2].SerializeAsString(),
                             states[2].stamp_ns()));
  EXPECT_EQ(builder.samples(), 6u);
  EXPECT_EQ(builder.newest_stamp_ns(), states[2].stamp_ns());

  std::string bytes;
  ASSERT_TRUE(builder.take(bytes));
  EXPECT_TRUE(builder.empty());
  Batch batch;
  ASSERT_TRUE(batch.ParseFromString(bytes));
  ASSERT_EQ(batch.slave_states_size(), 3);
  ASSERT_EQ(batch.master_commands_size(), 2);
  ASSERT_EQ(batch.link_size(), 1);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(batch.slave_states(i).SerializeAsString(),
              states[static_cast<std::size_t>(i)].SerializeAsString());
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(batch.master_commands(i).SerializeAsString(),
              commands[static_cast<std::size_t>(i)].SerializeAsString());
  }
  EXPECT_EQ(batch.link(0).SerializeAsString(), link.SerializeAsString());
  EXPECT_EQ(batch.dropped_total(), 0u);

  std::string untouched = "kept";
  EXPECT_FALSE(builder.take(untouched));  // empty: nothing sent
  EXPECT_EQ(untouched, "kept");
}

TEST(ViewBatch, ABatchAtItsBoundDropsAndCountsTheRest) {
  BatchBuilder builder(200);
  const std::string sample(60, 'x');
  int accepted = 0;
  for (int i = 0; i < 10; ++i) accepted += builder.append(BatchBuilder::kLink, sample, i) ? 1 : 0;
  // Each takes 62 bytes, and one is taken while the bound keeps room for its
  // worst-case tag and length (15): 2 x 62 + 75 <= 200 < 3 x 62 + 75.
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(builder.dropped_total(), 7u);
  std::string bytes;
  ASSERT_TRUE(builder.take(bytes));
  EXPECT_LE(bytes.size(), 200u + 11u);  // the dropped_total field after the bound
  Batch batch;
  ASSERT_TRUE(batch.ParseFromString(bytes));
  EXPECT_EQ(batch.link_size(), 3);
  EXPECT_EQ(batch.dropped_total(), 7u);
  // The next batch starts empty but keeps counting the total.
  ASSERT_TRUE(builder.append(BatchBuilder::kLink, sample, 11));
  ASSERT_TRUE(builder.take(bytes));
  ASSERT_TRUE(batch.ParseFromString(bytes));
  EXPECT_EQ(batch.link_size(), 1);
  EXPECT_EQ(batch.dropped_total(), 7u);
}

std::vector<std::string> topics(const std::vector<ChannelSpec>& specs) {
  std::vector<std::string> out;
  for (const auto& s : specs) out.push_back(s.topic);
  return out;
}

TEST(ViewChannels, TwoDomainsAndOne) {
  EXPECT_EQ(topics(make_channel_specs(true)),
            (std::vector<std::string>{"/master/command", "/master/state", "/slave/command",
                                      "/slave/state", "/link", "/netem/stats", "/batch"}));
  EXPECT_EQ(topics(make_channel_specs(false)),
            (std::vector<std::string>{"/command", "/state", "/link", "/netem/stats", "/batch"}));
}

TEST(ViewChannels, SpecsHaveUniqueIdsAndParsableSchemas) {
  for (const bool two : {true, false}) {
    std::set<ChannelId> ids;
    for (const ChannelSpec& s : make_channel_specs(two)) {
      EXPECT_GT(s.id, 0u);
      EXPECT_LE(s.id, channel_id::kMax);
      EXPECT_TRUE(ids.insert(s.id).second) << s.topic;
      EXPECT_EQ(s.encoding, "protobuf");
      EXPECT_EQ(s.schema_encoding, "protobuf");
      google::protobuf::FileDescriptorSet set;
      ASSERT_TRUE(set.ParseFromString(s.schema)) << s.topic;
      ASSERT_GT(set.file_size(), 0) << s.topic;
      // The message is defined in the last file (dependencies come first).
      const auto& file = set.file(set.file_size() - 1);
      bool found = false;
      for (const auto& m : file.message_type()) {
        found = found || file.package() + "." + m.name() == s.schema_name;
      }
      EXPECT_TRUE(found) << s.topic << " " << s.schema_name;
      EXPECT_EQ(stream_channel(Side::kOnly, Stream::kState) == s.id, s.topic == "/state");
    }
  }
  const auto specs = make_channel_specs(true);
  EXPECT_EQ(specs[0].schema_name, "ffteleop.record.ForceCommand");
  EXPECT_EQ(specs[3].schema_name, "ffteleop.record.SlaveState");
  EXPECT_EQ(specs[4].schema_name, "ffteleop.view.LinkDelay");
  EXPECT_EQ(specs[5].schema_name, "ffteleop.view.NetemStats");
}

TEST(ViewLinkDelay, CommandOneWay) {
  ForceCommand c;
  c.seq = 7;
  c.stamp_ns = 1'000'000'000;
  c.stream_id = 42;
  LinkDelay d;
  d.set_round_trip_s(9.0);  // reused message: cleared
  fill_link_delay(c, 1'012'500'000, 3, d);
  EXPECT_EQ(d.direction(), LINK_FORWARD);
  EXPECT_EQ(d.seq(), 7u);
  EXPECT_EQ(d.stamp_ns(), 1'000'000'000);
  EXPECT_EQ(d.reception_stamp_ns(), 1'012'500'000);
  EXPECT_EQ(d.stream_id(), 42u);
  EXPECT_EQ(d.domain(), 3);
  EXPECT_NEAR(d.one_way_delay_s(), 0.0125, 1e-12);
  EXPECT_FALSE(d.has_round_trip_s());
}

TEST(ViewLinkDelay, StateRoundTripOnceACommandWasApplied) {
  SlaveState s;
  s.seq = 100;
  s.stamp_ns = 2'000'000'000;
  s.command_seq = 90;
  s.command_stamp_ns = 1'900'000'000;
  LinkDelay d;
  fill_link_delay(s, 2'050'000'000, 0, d);
  EXPECT_EQ(d.direction(), LINK_BACKWARD);
  EXPECT_NEAR(d.one_way_delay_s(), 0.05, 1e-12);
  ASSERT_TRUE(d.has_round_trip_s());
  EXPECT_NEAR(d.round_trip_s(), 0.15, 1e-12);
  EXPECT_EQ(d.command_seq(), 90u);

  s.command_stamp_ns = 0;  // no command applied yet
  fill_link_delay(s, 2'050'000'000, 0, d);
  EXPECT_FALSE(d.has_round_trip_s());
  EXPECT_FALSE(round_trip_s(s, 5).has_value());
}

TEST(ViewLinkDelay, ClocksOutOfStepGiveNegativeDelays) {
  EXPECT_NEAR(seconds_between(2'000'000'000, 1'999'000'000), -0.001, 1e-12);
}

TEST(ViewNetemStats, FieldForField) {
  dds::NetemStatsSample in;
  in.stream_id = 11;
  in.seq = 12;
  in.stamp_ns = 13;
  in.elapsed_ns = 14;
  in.direction = dds::NetemDirection::kBackward;
  in.samples_in = 15;
  in.forwarded = 16;
  in.dropped = 17;
  in.over_limit = 18;
  in.duplicated = 19;
  in.reordered = 20;
  in.write_failures = 21;
  in.in_flight = 22;
  in.max_in_flight = 23;
  in.delay_count = 24;
  in.added_delay_p50_ms = 25.5;
  in.added_delay_p99_ms = 26.5;
  in.added_delay_max_ms = std::nan("");
  in.release_late_p99_us = 28.5;
  in.set_spec("delay 10ms loss 1%");
  NetemStats out;
  to_proto(in, true, out);
  EXPECT_EQ(out.stream_id(), 11u);
  EXPECT_EQ(out.seq(), 12u);
  EXPECT_EQ(out.stamp_ns(), 13);
  EXPECT_EQ(out.elapsed_ns(), 14);
  EXPECT_EQ(out.direction(), LINK_BACKWARD);
  EXPECT_EQ(out.samples_in(), 15u);
  EXPECT_EQ(out.forwarded(), 16u);
  EXPECT_EQ(out.dropped(), 17u);
  EXPECT_EQ(out.over_limit(), 18u);
  EXPECT_EQ(out.duplicated(), 19u);
  EXPECT_EQ(out.reordered(), 20u);
  EXPECT_EQ(out.write_failures(), 21u);
  EXPECT_EQ(out.in_flight(), 22u);
  EXPECT_EQ(out.max_in_flight(), 23u);
  EXPECT_EQ(out.delay_count(), 24u);
  EXPECT_EQ(out.added_delay_p50_ms(), 25.5);
  EXPECT_EQ(out.added_delay_p99_ms(), 26.5);
  EXPECT_TRUE(std::isnan(out.added_delay_max_ms()));
  EXPECT_EQ(out.release_late_p99_us(), 28.5);
  EXPECT_EQ(out.spec(), "delay 10ms loss 1%");
  in.direction = dds::NetemDirection::kForward;
  to_proto(in, true, out);
  EXPECT_EQ(out.direction(), LINK_FORWARD);
  to_proto(in, false, out);  // an enum value the IDL does not define
  EXPECT_EQ(out.direction(), LINK_DIRECTION_UNSPECIFIED);
  // A spec cut inside a UTF-8 character still serializes (proto3 strings).
  in.set_spec(std::string(255, 'x') + "\xc3\xa9");
  to_proto(in, true, out);
  std::string bytes;
  EXPECT_TRUE(out.SerializeToString(&bytes));
  NetemStats back;
  EXPECT_TRUE(back.ParseFromString(bytes));
  EXPECT_EQ(back.spec().substr(0, 255), std::string(255, 'x'));
}

TEST(ViewOptionsChecks, ReadyLine) {
  EXPECT_EQ(ready_line("127.0.0.1", 8765),
            "ffteleop-view: http://127.0.0.1:8765/ (Foxglove WebSocket ws://127.0.0.1:8765)");
  EXPECT_EQ(ready_line("::1", 9000),
            "ffteleop-view: http://[::1]:9000/ (Foxglove WebSocket ws://[::1]:9000)");
}

TEST(ViewOptionsChecks, BindAddress) {
  EXPECT_FALSE(bind_problem("127.0.0.1"));
  EXPECT_FALSE(bind_problem("0.0.0.0"));
  EXPECT_FALSE(bind_problem("::1"));
  const auto p = bind_problem("localhost");
  ASSERT_TRUE(p);
  EXPECT_NE(p->find("--bind localhost: not an IP address"), std::string::npos) << *p;
  EXPECT_TRUE(bind_problem("300.1.1.1"));
  EXPECT_TRUE(is_loopback("127.0.0.1"));
  EXPECT_TRUE(is_loopback("::1"));
  EXPECT_FALSE(is_loopback("0.0.0.0"));
}

class ScratchDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("view_logic_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ScratchDir, WebRootNeedsIndexHtml) {
  const auto p = web_root_problem(dir_.string());
  ASSERT_TRUE(p);
  EXPECT_NE(p->find((dir_ / "index.html").string()), std::string::npos) << *p;
  EXPECT_NE(p->find("deploy/build.sh"), std::string::npos) << *p;
  std::ofstream(dir_ / "index.html") << "<!doctype html>";
  EXPECT_FALSE(web_root_problem(dir_.string()));
}

// parse() with these arguments after the program name.
bool parse(ViewOptions& o, std::vector<std::string> args) {
  args.insert(args.begin(), "ffteleop-view");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return o.parse(static_cast<int>(argv.size()), argv.data());
}

std::string parse_error(std::vector<std::string> args) {
  ViewOptions o;
  try {
    parse(o, std::move(args));
  } catch (const boost::program_options::error& e) {
    return e.what();
  }
  return "";
}

TEST_F(ScratchDir, ParsesAndRefuses) {
  std::ofstream(dir_ / "index.html") << "<!doctype html>";
  const std::string root = dir_.string();
  ViewOptions o;
  ASSERT_TRUE(parse(o, {"--domain", "5", "--slave-domain", "6", "--port", "0", "--web-root", root,
                        "--duration", "1.5"}));
  EXPECT_EQ(o.domain, 5);
  ASSERT_TRUE(o.slave_domain);
  EXPECT_EQ(*o.slave_domain, 6);
  EXPECT_EQ(o.port, 0);
  EXPECT_EQ(o.bind_address, "127.0.0.1");
  EXPECT_EQ(o.network.identity, "view");
  ViewOptions one;
  ASSERT_TRUE(parse(one, {"--web-root", root}));
  EXPECT_FALSE(one.slave_domain);
  EXPECT_EQ(one.port, 8765);

  EXPECT_NE(parse_error({"--web-root", root, "--port", "65536"}).find("--port 65536: expected"),
            std::string::npos);
  EXPECT_NE(parse_error({"--web-root", root, "--port", "-1"}).find("--port -1"), std::string::npos);
  EXPECT_NE(parse_error({"--web-root", root, "--port", "http"}), "");
  EXPECT_NE(parse_error({"--web-root", root, "--bind", "example.org"}).find("not an IP address"),
            std::string::npos);
  EXPECT_NE(parse_error({"--web-root", root, "--domain", "3", "--slave-domain", "3"})
                .find("--slave-domain must differ"),
            std::string::npos);
  EXPECT_NE(parse_error({"--web-root", root, "--domain", "233"}).find("--domain 233"),
            std::string::npos);
  EXPECT_NE(parse_error({"--web-root", root, "--duration", "-1"}).find("--duration"),
            std::string::npos);
  EXPECT_NE(parse_error({"--web-root", (dir_ / "none").string()}).find("index.html"),
            std::string::npos);
}

TEST(ViewStatsJson, NamesEveryCounter) {
  ServerStats s;
  s.messages_sent = 12;
  const std::string j =
      stats_json({{4, "/slave/state", 10, 10, 1, 1}, {7, "/link", 3, 3, 0, 0}}, s, 15, 2.5);
  EXPECT_NE(j.find("\"/slave/state\": {\"id\": 4, \"received\": 10, \"published\": 10, "
                   "\"rejected\": 1, \"matched\": 1}"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"messages_sent\": 12"), std::string::npos) << j;
  EXPECT_NE(j.find("\"stop_signal\": 15"), std::string::npos) << j;
  EXPECT_NE(j.find("\"run_s\": 2.5"), std::string::npos) << j;
}

}  // namespace
}  // namespace ffteleop::view
