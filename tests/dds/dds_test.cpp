// ffteleop::dds against real Fast DDS: the XML profiles as Fast DDS parses
// them, the conversions, and samples, deadlines and liveliness between two
// participants in one process and between two processes. Every test runs on
// a domain no other test process uses (test_domain.hpp) and waits for
// conditions with a timeout, never a fixed sleep.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/edge/dds/conversions.hpp"
#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "common/edge/dds/participant_core.hpp"
#include "gtest/gtest.h"
#include "tests/dds/test_domain.hpp"
#include "tests/dds/test_samples.hpp"

namespace ffteleop::dds {
namespace {

using namespace std::chrono_literals;
using testing::bit_equal;
using testing::command_for;
using testing::state_for;
using testing::TestDomain;
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

// Generous: discovery normally takes milliseconds but docs/platform.md saw ~3 s
// after a missed first announcement, and CI machines are busy.
constexpr auto kMatchTimeout = 20s;

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Polls `condition` every millisecond until it holds or `timeout` passes.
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

// ---------------------------------------------------------------------------
// The profile file, as Fast DDS itself reads it.

class ProfilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    ASSERT_EQ(factory->load_XML_profiles_file(default_profiles_file()),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        << default_profiles_file();
    participant_ = factory->create_participant_with_profile(
        static_cast<fdds::DomainId_t>(domain_.id()), "ffteleop_participant_loopback");
    ASSERT_NE(participant_, nullptr);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    ASSERT_NE(publisher_, nullptr);
    ASSERT_NE(subscriber_, nullptr);
  }
  void TearDown() override {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  TestDomain domain_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

bool is_loopback_locator(const eprosima::fastrtps::rtps::Locator_t& locator) {
  return locator.kind == LOCATOR_KIND_UDPv4 &&
         eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator) == "127.0.0.1";
}

TEST_F(ProfilesTest, ParticipantUsesOnlyUdpOnLoopbackWithoutMulticast) {
  const fdds::DomainParticipantQos qos = participant_->get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  const auto* udp = dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(
      qos.transport().user_transports.front().get());
  ASSERT_NE(udp, nullptr) << "the one transport must be UDPv4";
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});

  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  EXPECT_TRUE(qos.wire_protocol().default_multicast_locator_list.empty());
  for (const auto& list : {builtin.metatrafficUnicastLocatorList, builtin.initialPeersList,
                           qos.wire_protocol().default_unicast_locator_list}) {
    ASSERT_FALSE(list.empty());
    for (const auto& locator : list) EXPECT_TRUE(is_loopback_locator(locator)) << locator;
  }
  EXPECT_LT(builtin.discovery_config.leaseDuration_announcementperiod,
            builtin.discovery_config.leaseDuration);
}

// Fast DDS 2.9.1 deadlocks between two participants of one process with
// intra-process delivery (see the XML).
TEST_F(ProfilesTest, IntraProcessDeliveryIsOff) {
  EXPECT_EQ(
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings().intraprocess_delivery,
      eprosima::fastrtps::INTRAPROCESS_OFF);
}

// The same checks for a writer or a reader QoS.
template <typename Qos>
void expect_stream_qos(const Qos& qos, const std::string& profile) {
  SCOPED_TRACE(profile);
  EXPECT_EQ(qos.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(qos.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(qos.history().depth, 1);
  EXPECT_EQ(qos.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(qos.deadline().period, eprosima::fastrtps::Duration_t(0, 10'000'000));
  EXPECT_EQ(qos.liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS);
  EXPECT_EQ(qos.liveliness().lease_duration, eprosima::fastrtps::Duration_t(0, 50'000'000));
  EXPECT_EQ(qos.data_sharing().kind(), fdds::DataSharingKind::OFF);
}

TEST_F(ProfilesTest, WritersAreBestEffortKeepLastOneWithDeadlineAndLiveliness) {
  for (const std::string profile : {"ffteleop_command_writer", "ffteleop_state_writer"}) {
    fdds::DataWriterQos qos;
    ASSERT_EQ(publisher_->get_datawriter_qos_from_profile(profile, qos),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        << profile;
    expect_stream_qos(qos, profile);
    EXPECT_EQ(qos.liveliness().announcement_period, eprosima::fastrtps::Duration_t(0, 12'500'000))
        << profile;
    EXPECT_EQ(qos.publish_mode().kind, fdds::SYNCHRONOUS_PUBLISH_MODE) << profile;
  }
}

TEST_F(ProfilesTest, ReadersAreBestEffortKeepLastOneWithDeadlineAndLiveliness) {
  for (const std::string profile : {"ffteleop_command_reader", "ffteleop_state_reader"}) {
    fdds::DataReaderQos qos;
    ASSERT_EQ(subscriber_->get_datareader_qos_from_profile(profile, qos),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        << profile;
    expect_stream_qos(qos, profile);
  }
}

// ---------------------------------------------------------------------------
// Conversions.

TEST(ConversionsTest, CommandRoundTripIsBitExact) {
  for (std::uint64_t seq = 0; seq < 64; ++seq) {
    const ForceCommand in = command_for(seq);
    ffteleop::msg::ForceCommand wire;
    to_wire(in, wire);
    ForceCommand out;
    ASSERT_TRUE(from_wire(wire, out));
    EXPECT_TRUE(bit_equal(in, out)) << "seq " << seq;
  }
}

TEST(ConversionsTest, StateRoundTripIsBitExact) {
  for (std::uint64_t seq = 0; seq < 64; ++seq) {
    const SlaveState in = state_for(seq);
    ffteleop::msg::SlaveState wire;
    to_wire(in, wire);
    SlaveState out;
    ASSERT_TRUE(from_wire(wire, out));
    EXPECT_TRUE(bit_equal(in, out)) << "seq " << seq;
  }
}

TEST(ConversionsTest, EnumsMapByName) {
  ffteleop::msg::ForceCommand command;
  ForceCommand c;
  c.phase = OperatorPhase::kPush;
  to_wire(c, command);
  EXPECT_EQ(command.phase(), ffteleop::msg::PUSH);
  c.phase = OperatorPhase::kMove;
  to_wire(c, command);
  EXPECT_EQ(command.phase(), ffteleop::msg::MOVE);

  ffteleop::msg::SlaveState state;
  SlaveState s;
  for (const auto& [core, wire] : {std::pair{SlaveStatus::kActive, ffteleop::msg::ACTIVE},
                                   std::pair{SlaveStatus::kSafeHold, ffteleop::msg::SAFE_HOLD},
                                   std::pair{SlaveStatus::kFault, ffteleop::msg::FAULT}}) {
    s.status = core;
    to_wire(s, state);
    EXPECT_EQ(state.status(), wire);
  }
}

TEST(ConversionsTest, UnknownEnumValuesAreRejected) {
  ffteleop::msg::ForceCommand command;
  command.phase(static_cast<ffteleop::msg::OperatorPhase>(2));
  ForceCommand c;
  EXPECT_FALSE(from_wire(command, c));

  ffteleop::msg::SlaveState state;
  state.status(static_cast<ffteleop::msg::SlaveStatus>(0x100));
  SlaveState s;
  EXPECT_FALSE(from_wire(state, s));
}

// ---------------------------------------------------------------------------
// Participant set-up errors name their cause.

TEST(ParticipantTest, MissingProfileFileIsReported) {
  TestDomain domain;
  ParticipantOptions options = options_for(domain, "t");
  options.profiles_file = "/nonexistent/profiles.xml";
  try {
    Participant p(options);
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/profiles.xml"), std::string::npos)
        << e.what();
  }
}

TEST(ParticipantTest, UnknownProfilesAreReported) {
  TestDomain domain;
  ParticipantOptions options = options_for(domain, "t");
  options.participant_profile = "no_such_participant";
  try {
    Participant p(options);
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_participant"), std::string::npos) << e.what();
  }

  Participant p(options_for(domain, "t"));
  try {
    CommandWriter w(p, "no_such_writer");
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_writer"), std::string::npos) << e.what();
  }
}

TEST(ParticipantTest, DomainOutOfRangeIsReported) {
  ParticipantOptions options;
  options.domain_id = 233;
  EXPECT_THROW(Participant p(options), DdsError);
}

TEST(ParticipantTest, EnvironmentOverridesTheProfileFile) {
  ASSERT_EQ(setenv("FFTELEOP_DDS_PROFILES", "/tmp/elsewhere.xml", 1), 0);
  EXPECT_EQ(default_profiles_file(), "/tmp/elsewhere.xml");
  ASSERT_EQ(unsetenv("FFTELEOP_DDS_PROFILES"), 0);
  EXPECT_TRUE(std::filesystem::is_regular_file(default_profiles_file())) << default_profiles_file();
}

// Fast DDS 2.9.1 alone would number a process's participants 0, 1, 2, ...
// for good, and peers only look for numbers below maxInitialPeersRange (10).
TEST(ParticipantTest, ParticipantsCreatedLateInAProcessStillDiscoverEachOther) {
  TestDomain domain;
  for (int i = 0; i < 12; ++i) {
    Participant p(options_for(domain, "short-lived-" + std::to_string(i)));
  }
  Participant master(options_for(domain, "late-master"));
  Participant slave(options_for(domain, "late-slave"));
  CommandWriter writer(master);
  CommandReader reader(slave);
  EXPECT_TRUE(writer.wait_for_match(kMatchTimeout));
  EXPECT_TRUE(reader.wait_for_match(kMatchTimeout));
}

// ---------------------------------------------------------------------------
// Every UDP socket the participant opens is bound to 127.0.0.1: nothing is
// received from, or sent from, another interface.

// Inodes of the sockets this process has open.
std::set<std::string> own_socket_inodes() {
  std::set<std::string> inodes;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(entry.path(), ec).string();
    if (!ec && target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
  }
  return inodes;
}

struct UdpSocket {
  std::string local;  // hex address:port, as in /proc/net/udp
  std::string inode;
};

std::vector<UdpSocket> udp_sockets(const std::string& table) {
  std::vector<UdpSocket> sockets;
  std::ifstream in(table);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string sl, local, remote, st, queues, tr, retr, uid, timeout, inode;
    fields >> sl >> local >> remote >> st >> queues >> tr >> retr >> uid >> timeout >> inode;
    sockets.push_back({local, inode});
  }
  return sockets;
}

TEST(LoopbackTest, AllDdsSocketsAreBoundToLoopback) {
  TestDomain domain;
  const std::set<std::string> before = own_socket_inodes();
  Participant p(options_for(domain, "loopback-check"));
  CommandWriter writer(p);
  CommandReader reader(p);
  ASSERT_TRUE(reader.wait_for_match(kMatchTimeout));

  std::set<std::string> dds;
  for (const auto& inode : own_socket_inodes()) {
    if (before.count(inode) == 0) dds.insert(inode);
  }
  ASSERT_FALSE(dds.empty());
  int udp4 = 0;
  for (const auto& s : udp_sockets("/proc/self/net/udp")) {
    if (dds.count(s.inode) == 0) continue;
    ++udp4;
    // 0100007F is 127.0.0.1 in the kernel's little-endian hex.
    EXPECT_EQ(s.local.substr(0, 8), "0100007F") << "UDP socket bound to " << s.local;
  }
  EXPECT_GT(udp4, 0);
  for (const auto& s : udp_sockets("/proc/self/net/udp6")) {
    EXPECT_EQ(dds.count(s.inode), 0u) << "UDPv6 socket " << s.local;
  }
}

// ---------------------------------------------------------------------------
// Two participants in one process.

class InProcessTest : public ::testing::Test {
 protected:
  TestDomain domain_;
  Participant master_{options_for(domain_, "test-master")};
  Participant slave_{options_for(domain_, "test-slave")};
};

TEST_F(InProcessTest, SamplesArriveIntactWithSaneStamps) {
  CommandWriter command_writer(master_);
  StateReader state_reader(master_);
  CommandReader command_reader(slave_);
  StateWriter state_writer(slave_);

  const auto t0 = Clock::now();
  ASSERT_TRUE(command_writer.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(command_reader.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(state_writer.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(state_reader.wait_for_match(kMatchTimeout));
  std::printf("in-process discovery (4 endpoints matched): %.1f ms\n", ms_since(t0));

  std::array<Received<ForceCommand>, 4> commands;
  std::array<Received<SlaveState>, 4> states;
  // Lock step: each sample is taken before the next is written, so KEEP_LAST
  // 1 drops none and every one is checked. Best effort on loopback may still
  // lose one; the next seq then goes through.
  int received = 0;
  for (std::uint64_t seq = 1; seq <= 200; ++seq) {
    const std::int64_t before_write = realtime_ns();
    ASSERT_TRUE(command_writer.write(command_for(seq)));
    ASSERT_TRUE(state_writer.write(state_for(seq)));
    const std::int64_t after_write = realtime_ns();

    std::size_t nc = 0;
    std::size_t ns = 0;
    const bool arrived = eventually(
        [&] {
          if (nc == 0) nc = command_reader.take(commands);
          if (ns == 0) ns = state_reader.take(states);
          return nc > 0 && ns > 0;
        },
        200ms);
    const std::int64_t after_take = realtime_ns();
    if (!arrived) continue;
    ++received;
    ASSERT_EQ(nc, 1u);
    ASSERT_EQ(ns, 1u);
    EXPECT_TRUE(bit_equal(commands[0].sample, command_for(seq))) << "command seq " << seq;
    EXPECT_TRUE(bit_equal(states[0].sample, state_for(seq))) << "state seq " << seq;
    for (const auto& [source, reception] :
         {std::pair{commands[0].source_stamp_ns, commands[0].reception_stamp_ns},
          std::pair{states[0].source_stamp_ns, states[0].reception_stamp_ns}}) {
      EXPECT_GE(source, before_write);
      EXPECT_LE(source, after_write);
      EXPECT_GE(reception, source);
      EXPECT_LE(reception, after_take);
    }
  }
  EXPECT_GE(received, 195);
  // Nothing more than what was written.
  EXPECT_EQ(command_reader.take(commands), 0u);
  EXPECT_EQ(command_reader.status().rejected_total, 0u);
}

// A writer that sends the IDL types as they are, enums included: what a
// foreign or newer writer may put on the wire.
class RawWriter {
 public:
  RawWriter(Participant& participant, fdds::Topic* topic, const std::string& profile)
      : core_(participant.core()) {
    fdds::DataWriterQos qos;
    EXPECT_EQ(core_->publisher->get_datawriter_qos_from_profile(profile, qos),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
    writer_ = core_->publisher->create_datawriter(topic, qos);
  }
  ~RawWriter() {
    if (writer_ != nullptr) core_->publisher->delete_datawriter(writer_);
  }
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;
  bool ok() const { return writer_ != nullptr; }
  bool write(void* sample) { return writer_->write(sample); }
  bool wait_for_match() const {
    return eventually(
        [&] {
          fdds::PublicationMatchedStatus status;
          writer_->get_publication_matched_status(status);
          return status.current_count > 0;
        },
        std::chrono::duration_cast<std::chrono::milliseconds>(kMatchTimeout));
  }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
  fdds::DataWriter* writer_ = nullptr;
};

// Sends samples until one arrives; returns how many take() delivered.
template <typename Reader, typename Sample>
std::size_t write_until_taken(RawWriter& writer, void* wire, Reader& reader,
                              std::span<Received<Sample>> out) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    EXPECT_TRUE(writer.write(wire));
    std::size_t n = 0;
    if (eventually([&] { return (n = reader.take(out)) > 0; }, 200ms)) return n;
  }
  return 0;
}

// A sample whose enum has no meaning is not lost inside take(): it is
// delivered flagged, every other field exact and the enum a safe stand-in,
// so that the caller can record it as rejected.
TEST_F(InProcessTest, SamplesWithAnUndefinedEnumAreDeliveredFlagged) {
  RawWriter raw_commands(master_, master_.core()->command_topic, "ffteleop_command_writer");
  RawWriter raw_states(slave_, slave_.core()->state_topic, "ffteleop_state_writer");
  ASSERT_TRUE(raw_commands.ok() && raw_states.ok());
  CommandReader command_reader(slave_);
  StateReader state_reader(master_);
  ASSERT_TRUE(raw_commands.wait_for_match());
  ASSERT_TRUE(raw_states.wait_for_match());
  ASSERT_TRUE(command_reader.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(state_reader.wait_for_match(kMatchTimeout));

  std::array<Received<ForceCommand>, 4> commands;
  ffteleop::msg::ForceCommand command_wire;
  to_wire(command_for(7), command_wire);
  command_wire.phase(static_cast<ffteleop::msg::OperatorPhase>(7));
  ASSERT_EQ(write_until_taken(raw_commands, &command_wire, command_reader,
                              std::span<Received<ForceCommand>>(commands)),
            1u)
      << "the sample was dropped inside take()";
  EXPECT_FALSE(commands[0].wire_valid);
  EXPECT_EQ(commands[0].wire_enum, 7);
  ForceCommand expected_command = command_for(7);
  expected_command.phase = OperatorPhase::kMove;
  EXPECT_TRUE(bit_equal(commands[0].sample, expected_command)) << "numeric fields converted";
  EXPECT_GT(commands[0].source_stamp_ns, 0);
  EXPECT_GT(commands[0].reception_stamp_ns, 0);
  EXPECT_GE(command_reader.status().rejected_total, 1u);

  // A valid sample after it is delivered as valid (the flag is per sample).
  to_wire(command_for(8), command_wire);
  ASSERT_EQ(write_until_taken(raw_commands, &command_wire, command_reader,
                              std::span<Received<ForceCommand>>(commands)),
            1u);
  EXPECT_TRUE(commands[0].wire_valid);
  EXPECT_EQ(commands[0].wire_enum, 0);
  EXPECT_TRUE(bit_equal(commands[0].sample, command_for(8)));

  std::array<Received<SlaveState>, 4> states;
  ffteleop::msg::SlaveState state_wire;
  to_wire(state_for(4), state_wire);  // ACTIVE
  state_wire.status(static_cast<ffteleop::msg::SlaveStatus>(0x100));
  ASSERT_EQ(write_until_taken(raw_states, &state_wire, state_reader,
                              std::span<Received<SlaveState>>(states)),
            1u)
      << "the sample was dropped inside take()";
  EXPECT_FALSE(states[0].wire_valid);
  EXPECT_EQ(states[0].wire_enum, 0x100);
  SlaveState expected_state = state_for(4);
  expected_state.status = SlaveStatus::kFault;
  EXPECT_TRUE(bit_equal(states[0].sample, expected_state)) << "numeric fields converted";
  EXPECT_GE(state_reader.status().rejected_total, 1u);
}

// The reception stamp is Fast DDS's (when the sample reached the reader), not
// the fallback (the time of take()).
TEST_F(InProcessTest, ReceptionStampComesFromDds) {
  CommandWriter writer(master_);
  CommandReader reader(slave_);
  ASSERT_TRUE(writer.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(reader.wait_for_match(kMatchTimeout));
  std::array<Received<ForceCommand>, 4> buffer;
  int checked = 0;
  for (std::uint64_t seq = 1; seq <= 20 && checked < 5; ++seq) {
    ASSERT_TRUE(writer.write(command_for(seq)));
    // Let the sample arrive well before we take it.
    std::this_thread::sleep_for(20ms);
    const std::int64_t before_take = realtime_ns();
    if (reader.take(buffer) != 1) continue;  // late on a busy machine: try the next
    EXPECT_LT(buffer[0].reception_stamp_ns, before_take);
    EXPECT_GE(buffer[0].reception_stamp_ns, buffer[0].source_stamp_ns);
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST_F(InProcessTest, DeadlineMissesCountWhenTheWriterStops) {
  CommandWriter writer(master_);
  CommandReader reader(slave_);
  ASSERT_TRUE(writer.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(reader.wait_for_match(kMatchTimeout));

  // 1 kHz for 200 ms, taking as the real-time loop would.
  std::array<Received<ForceCommand>, 4> buffer;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  int taken = 0;
  Clock::time_point last_write;
  for (std::uint64_t seq = 1; seq <= 200; ++seq) {
    ASSERT_TRUE(writer.write(command_for(seq)));
    last_write = Clock::now();
    taken += static_cast<int>(reader.take(buffer));
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  const EndpointStatus reader_before = reader.status();
  const EndpointStatus writer_before = writer.status();
  // How many are taken depends on scheduling (the sample of this iteration
  // may still be in flight); only that the stream flowed matters here.
  EXPECT_GT(taken, 0);

  ASSERT_TRUE(eventually(
      [&] { return reader.status().deadline_missed_total > reader_before.deadline_missed_total; },
      2s));
  const double reader_ms = ms_since(last_write);
  ASSERT_TRUE(eventually(
      [&] { return writer.status().deadline_missed_total > writer_before.deadline_missed_total; },
      2s));
  std::printf("deadline 10 ms: reader miss %.1f ms, writer miss %.1f ms after the last write\n",
              reader_ms, ms_since(last_write));
  // About 9 ms on an idle machine (Fast DDS reports about 1 ms early). No
  // bound is asserted: on a busy machine the writer itself may be late with
  // its last samples, which moves the miss either way. ProfilesTest checks
  // the period.
  // Silent is not dead: the writer's participant still asserts liveliness.
  // "Eventually": on an overloaded machine an assertion can be late, and
  // liveliness then flaps back within one assertion period.
  EXPECT_TRUE(eventually([&] { return reader.status().alive_writers == 1; }, 1s));
  EXPECT_EQ(reader.status().matched, 1);

  // Misses keep counting while the writer stays silent (one per period).
  const std::uint64_t misses = reader.status().deadline_missed_total;
  EXPECT_TRUE(eventually([&] { return reader.status().deadline_missed_total >= misses + 3; }, 2s));
}

TEST_F(InProcessTest, ParticipantMayGoBeforeItsEndpoints) {
  auto participant = std::make_unique<Participant>(options_for(domain_, "short-lived"));
  auto writer = std::make_unique<StateWriter>(*participant);
  participant.reset();
  EXPECT_TRUE(writer->write(state_for(1)));
  writer.reset();  // deletes the DDS entities now, without crashing
}

// ---------------------------------------------------------------------------
// Two processes: dds_test_peer writes both streams, says so on its stdout
// (a pipe to us), goes silent, and is then killed with SIGKILL.

class PeerProcess {
 public:
  PeerProcess(int domain, int stream_ms) {
    const std::string domain_arg = std::to_string(domain);
    const std::string stream_arg = std::to_string(stream_ms);
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec (we have threads).
      prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive a crashed test
      dup2(fds[1], STDOUT_FILENO);       // dup2 clears O_CLOEXEC on the copy
      execl(DDS_TEST_PEER, DDS_TEST_PEER, "--domain", domain_arg.c_str(), "--stream-ms",
            stream_arg.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    stdout_ = fds[0];
    fcntl(stdout_, F_SETFL, O_NONBLOCK);
  }
  ~PeerProcess() {
    if (pid_ > 0) kill9();
    if (stdout_ >= 0) close(stdout_);
  }
  PeerProcess(const PeerProcess&) = delete;
  PeerProcess& operator=(const PeerProcess&) = delete;

  bool started() const { return pid_ > 0 && stdout_ >= 0; }

  // True once the peer has printed `word` (non-blocking).
  bool said(const std::string& word) {
    char buffer[256];
    for (ssize_t n; (n = read(stdout_, buffer, sizeof buffer)) > 0;) output_.append(buffer, n);
    return output_.find(word) != std::string::npos;
  }

  // SIGKILL and reap; returns the wait status.
  int kill9() {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_ = -1;
  int stdout_ = -1;
  std::string output_;
};

TEST(TwoProcessTest, StreamsThenDeadlineThenLivelinessAfterKill) {
  TestDomain domain;
  Participant master(options_for(domain, "test-master"));
  CommandReader commands(master);
  StateReader states(master);

  constexpr int kStreamMs = 500;
  const auto spawned = Clock::now();
  PeerProcess peer(domain.id(), kStreamMs);
  ASSERT_TRUE(peer.started());
  ASSERT_TRUE(commands.wait_for_match(kMatchTimeout));
  ASSERT_TRUE(states.wait_for_match(kMatchTimeout));
  std::printf("two-process discovery (exec to both readers matched): %.1f ms\n", ms_since(spawned));

  // Poll at about 1 kHz, checking every sample that arrives, until the peer
  // has said it stopped writing and both readers then missed a deadline. (A
  // deadline miss alone does not mean "stopped": a busy machine can stall the
  // stream for more than 10 ms.)
  std::array<Received<ForceCommand>, 8> cbuf;
  std::array<Received<SlaveState>, 8> sbuf;
  std::uint64_t last_command = 0;
  std::uint64_t last_state = 0;
  int command_count = 0;
  int state_count = 0;
  bool streamed = false;
  std::uint64_t command_misses_at_stop = 0;
  std::uint64_t state_misses_at_stop = 0;
  const bool silent = eventually(
      [&] {
        const std::size_t nc = commands.take(cbuf);
        const std::size_t ns = states.take(sbuf);
        const std::int64_t now = realtime_ns();
        for (std::size_t i = 0; i < nc; ++i) {
          const auto& r = cbuf[i];
          EXPECT_TRUE(bit_equal(r.sample, command_for(r.sample.seq))) << "seq " << r.sample.seq;
          EXPECT_GT(r.sample.seq, last_command);
          EXPECT_GT(r.source_stamp_ns, 0);
          EXPECT_GE(r.reception_stamp_ns, r.source_stamp_ns);
          EXPECT_LE(r.reception_stamp_ns, now);
          EXPECT_LT(r.reception_stamp_ns - r.source_stamp_ns, 1'000'000'000) << "1 s in flight";
          last_command = r.sample.seq;
          ++command_count;
        }
        for (std::size_t i = 0; i < ns; ++i) {
          const auto& r = sbuf[i];
          EXPECT_TRUE(bit_equal(r.sample, state_for(r.sample.seq))) << "seq " << r.sample.seq;
          EXPECT_GT(r.sample.seq, last_state);
          last_state = r.sample.seq;
          ++state_count;
        }
        if (!streamed) {
          streamed = peer.said("streamed");
          command_misses_at_stop = commands.status().deadline_missed_total;
          state_misses_at_stop = states.status().deadline_missed_total;
          return false;
        }
        // The last samples too: a starved receive thread may still hold them
        // when the deadline fires (from the sample before them).
        return commands.status().deadline_missed_total > command_misses_at_stop &&
               states.status().deadline_missed_total > state_misses_at_stop &&
               last_command == static_cast<std::uint64_t>(kStreamMs) &&
               last_state == static_cast<std::uint64_t>(kStreamMs);
      },
      std::chrono::milliseconds(kMatchTimeout) + 10s);
  ASSERT_TRUE(streamed) << "the peer never finished its stream";
  ASSERT_TRUE(silent) << "no deadline miss after the peer stopped writing, or its last samples "
                         "never arrived (last command "
                      << last_command << ", last state " << last_state << ")";
  std::printf("received %d of %d commands, %d of %d states (best effort, 1 ms polling)\n",
              command_count, kStreamMs, state_count, kStreamMs);
  // KEEP_LAST 1 with 1 ms polling drops samples whenever polling falls behind
  // (most of them on an overloaded machine): that is the polling, not DDS, so
  // no rate is asserted (dds_pingpong measures losses). The last sample stays
  // in the reader's history until taken, so it must arrive.
  EXPECT_GT(command_count, 0);
  EXPECT_GT(state_count, 0);
  EXPECT_EQ(last_command, static_cast<std::uint64_t>(kStreamMs));
  EXPECT_EQ(last_state, static_cast<std::uint64_t>(kStreamMs));

  // Silent but alive (see DeadlineMissesCountWhenTheWriterStops for the
  // "eventually").
  EXPECT_TRUE(eventually([&] { return commands.status().alive_writers == 1; }, 1s));
  EXPECT_TRUE(eventually([&] { return states.status().alive_writers == 1; }, 1s));
  const std::uint64_t command_losses = commands.status().liveliness_lost_total;
  const std::uint64_t state_losses = states.status().liveliness_lost_total;
  if (command_losses + state_losses > 0) {
    std::printf("note: %llu false liveliness losses before the kill (busy machine)\n",
                static_cast<unsigned long long>(command_losses + state_losses));
  }

  const auto killed = Clock::now();
  const int wait_status = peer.kill9();
  ASSERT_TRUE(WIFSIGNALED(wait_status) && WTERMSIG(wait_status) == SIGKILL)
      << "the peer exited by itself (status " << wait_status << ") before the kill";
  ASSERT_TRUE(eventually(
      [&] {
        return commands.status().liveliness_lost_total > command_losses &&
               states.status().liveliness_lost_total > state_losses &&
               commands.status().alive_writers == 0 && states.status().alive_writers == 0;
      },
      2s));
  std::printf("liveliness lost (lease 50 ms) %.1f ms after kill -9\n", ms_since(killed));
}

}  // namespace
}  // namespace ffteleop::dds
