// ffteleop/netem_stats against real Fast DDS (idl/ffteleop.idl, NetemStats):
// its profiles as Fast DDS parses them, the conversions, a write/take round
// trip and a reader joining late. Every test runs on a domain of its own
// (test_domain.hpp) and waits with a timeout, never a fixed sleep.
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <limits>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "common/edge/dds/conversions.hpp"
#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "gtest/gtest.h"
#include "tests/dds/test_domain.hpp"

namespace ffteleop::dds {
namespace {

using namespace std::chrono_literals;
using testing::TestDomain;
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

constexpr auto kMatchTimeout = 20s;  // as dds_test.cpp

template <typename Condition>
bool eventually(Condition condition, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!condition()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

ParticipantOptions options_for(const TestDomain& domain, const std::string& name) {
  ParticipantOptions options;
  options.domain_id = domain.id();
  options.name = name;
  return options;
}

// Every field a function of (seq, direction); NaN and infinities included.
NetemStatsSample stats_for(std::uint64_t seq, NetemDirection direction) {
  NetemStatsSample s;
  const std::uint64_t d = direction == NetemDirection::kForward ? 0 : 1;
  s.stream_id = 0xfeed'0000'0000'0000ull + 7;
  s.seq = seq;
  s.stamp_ns = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(seq);
  s.elapsed_ns = static_cast<std::int64_t>(seq) * 1'000'000'000;
  s.direction = direction;
  s.samples_in = 1000 * seq + d;
  s.forwarded = 990 * seq + d;
  s.dropped = 10 * seq;
  s.over_limit = seq + 1;
  s.duplicated = seq + 2;
  s.reordered = seq + 3;
  s.write_failures = seq + 4;
  s.in_flight = 100 + d;
  s.max_in_flight = 200 + d;
  s.delay_count = std::numeric_limits<std::uint64_t>::max() - seq;
  s.added_delay_p50_ms = 100.0 + static_cast<double>(seq) / 3.0;
  s.added_delay_p99_ms = std::bit_cast<double>(std::uint64_t{0x7ff8'0000'dead'beef} + seq);
  s.added_delay_max_ms = -std::numeric_limits<double>::infinity();
  s.release_late_p99_us = std::numeric_limits<double>::denorm_min();
  (void)s.set_spec(d == 0 ? "delay 100ms 10ms loss 1%" : "delay 50ms");
  return s;
}

bool bit_equal(const NetemStatsSample& a, const NetemStatsSample& b) {
  auto same = [](double x, double y) {
    return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
  };
  return a.stream_id == b.stream_id && a.seq == b.seq && a.stamp_ns == b.stamp_ns &&
         a.elapsed_ns == b.elapsed_ns && a.direction == b.direction &&
         a.samples_in == b.samples_in && a.forwarded == b.forwarded && a.dropped == b.dropped &&
         a.over_limit == b.over_limit && a.duplicated == b.duplicated &&
         a.reordered == b.reordered && a.write_failures == b.write_failures &&
         a.in_flight == b.in_flight && a.max_in_flight == b.max_in_flight &&
         a.delay_count == b.delay_count && same(a.added_delay_p50_ms, b.added_delay_p50_ms) &&
         same(a.added_delay_p99_ms, b.added_delay_p99_ms) &&
         same(a.added_delay_max_ms, b.added_delay_max_ms) &&
         same(a.release_late_p99_us, b.release_late_p99_us) && a.spec_text() == b.spec_text();
}

TEST(NetemStatsProfilesTest, ReliableTransientLocalKeepingTheLastOfEachDirection) {
  TestDomain domain;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(default_profiles_file()), ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipant* participant = factory->create_participant_with_profile(
      static_cast<fdds::DomainId_t>(domain.id()), "ffteleop_participant_loopback");
  ASSERT_NE(participant, nullptr);
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataWriterQos w;
  fdds::DataReaderQos r;
  EXPECT_EQ(publisher->get_datawriter_qos_from_profile("ffteleop_netem_stats_writer", w),
            ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(subscriber->get_datareader_qos_from_profile("ffteleop_netem_stats_reader", r),
            ReturnCode_t::RETCODE_OK);
  participant->delete_contained_entities();
  factory->delete_participant(participant);

  EXPECT_EQ(w.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, 2);  // one sample per direction
  EXPECT_EQ(w.publish_mode().kind, fdds::ASYNCHRONOUS_PUBLISH_MODE);
  EXPECT_EQ(w.deadline().period, eprosima::fastrtps::c_TimeInfinite);
  EXPECT_EQ(w.data_sharing().kind(), fdds::DataSharingKind::OFF);
  EXPECT_EQ(r.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(r.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_GE(r.history().depth, 2);
  EXPECT_EQ(r.deadline().period, eprosima::fastrtps::c_TimeInfinite);
  EXPECT_EQ(r.data_sharing().kind(), fdds::DataSharingKind::OFF);
}

TEST(NetemStatsConversionsTest, RoundTripIsBitExact) {
  for (std::uint64_t seq = 1; seq < 16; ++seq) {
    for (const NetemDirection d : {NetemDirection::kForward, NetemDirection::kBackward}) {
      const NetemStatsSample in = stats_for(seq, d);
      ffteleop::msg::NetemStats wire;
      to_wire(in, wire);
      NetemStatsSample out;
      ASSERT_TRUE(from_wire(wire, out));
      EXPECT_TRUE(bit_equal(in, out)) << "seq " << seq;
    }
  }
  ffteleop::msg::NetemStats wire;
  NetemStatsSample s;
  s.direction = NetemDirection::kBackward;
  to_wire(s, wire);
  EXPECT_EQ(wire.direction(), ffteleop::msg::BACKWARD);
  s.direction = NetemDirection::kForward;
  to_wire(s, wire);
  EXPECT_EQ(wire.direction(), ffteleop::msg::FORWARD);
}

TEST(NetemStatsConversionsTest, SpecIsCutAt256BytesAndAnUnknownDirectionRejected) {
  NetemStatsSample s;
  const std::string longer(300, 'x');
  EXPECT_FALSE(s.set_spec(longer));
  EXPECT_EQ(s.spec_text(), longer.substr(0, 256));
  EXPECT_TRUE(s.set_spec(longer.substr(0, 256)));
  ffteleop::msg::NetemStats wire;
  to_wire(s, wire);
  NetemStatsSample out;
  ASSERT_TRUE(from_wire(wire, out));
  EXPECT_EQ(out.spec_text(), longer.substr(0, 256));

  wire.direction(static_cast<ffteleop::msg::NetemDirection>(2));
  EXPECT_FALSE(from_wire(wire, out));
}

class NetemStatsInProcessTest : public ::testing::Test {
 protected:
  TestDomain domain_;
  Participant netem_{options_for(domain_, "test-netem")};
  Participant view_{options_for(domain_, "test-view")};
};

TEST_F(NetemStatsInProcessTest, SamplesArriveIntactAndInOrder) {
  NetemStatsWriter writer(netem_);
  int notified = 0;
  std::atomic<int> data_available{0};
  NetemStatsReader reader(view_, "ffteleop_netem_stats_reader", [&] { ++data_available; });
  ASSERT_TRUE(writer.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(reader.wait_for_match(kMatchTimeout));

  std::vector<NetemStatsSample> sent;
  for (std::uint64_t seq = 1; seq <= 3; ++seq) {
    for (const NetemDirection d : {NetemDirection::kForward, NetemDirection::kBackward}) {
      sent.push_back(stats_for(seq, d));
      ASSERT_TRUE(writer.write(sent.back()));
    }
    // Reliable, but the writer keeps only 2: take each pair before the next.
    std::array<Received<NetemStatsSample>, 8> batch;
    std::size_t got = 0;
    ASSERT_TRUE(eventually(
        [&] {
          got += reader.take(std::span(batch).subspan(got));
          return got >= 2;
        },
        5s));
    ASSERT_EQ(got, 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_TRUE(batch[i].wire_valid);
      EXPECT_TRUE(bit_equal(batch[i].sample, sent[sent.size() - 2 + i])) << "seq " << seq;
      EXPECT_GT(batch[i].source_stamp_ns, 0);
    }
    notified = data_available.load();
  }
  EXPECT_GE(notified, 1);  // the DataAvailable callback ran
  EXPECT_EQ(reader.status().rejected_total, 0u);
}

TEST_F(NetemStatsInProcessTest, ALateReaderGetsTheLatestOfEachDirection) {
  NetemStatsWriter writer(netem_);
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    for (const NetemDirection d : {NetemDirection::kForward, NetemDirection::kBackward}) {
      ASSERT_TRUE(writer.write(stats_for(seq, d)));
    }
  }
  // Joins after every write: TRANSIENT_LOCAL hands it what the writer kept.
  NetemStatsReader reader(view_);
  ASSERT_TRUE(reader.wait_for_match(kMatchTimeout));
  std::array<Received<NetemStatsSample>, 8> batch;
  std::size_t got = 0;
  ASSERT_TRUE(eventually(
      [&] {
        got += reader.take(std::span(batch).subspan(got));
        return got >= 2;
      },
      5s));
  // Nothing else follows: the writer kept only the last pair.
  std::this_thread::sleep_for(200ms);
  got += reader.take(std::span(batch).subspan(got));
  ASSERT_EQ(got, 2u);
  EXPECT_TRUE(bit_equal(batch[0].sample, stats_for(5, NetemDirection::kForward)));
  EXPECT_TRUE(bit_equal(batch[1].sample, stats_for(5, NetemDirection::kBackward)));
}

}  // namespace
}  // namespace ffteleop::dds
