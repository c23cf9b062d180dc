#include "common/dds/participant.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>

#include "common/dds/participant_core.hpp"
#include "idl/dds/ffteleopPubSubTypes.h"

#ifndef FFTELEOP_SOURCE_DIR
#error "FFTELEOP_SOURCE_DIR must be defined (common/dds/CMakeLists.txt)"
#endif

namespace ffteleop::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// The RTPS port formula (7400 + 250 * domain + offsets) leaves UDP ports only
// up to domain 232.
constexpr int kMaxDomainId = 232;

std::string where(const std::string& profiles_file) { return "DDS profiles " + profiles_file; }

bool udp_port_free_on_loopback(std::uint32_t port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool free = bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  close(fd);
  return free;
}

// Fast DDS 2.9.1 numbers the participants of a process 0, 1, 2, ... and never
// reuses a number after deletion, while peers announce themselves only to the
// well-known ports of participants 0 .. maxInitialPeersRange-1 (we have no
// multicast). A process creating more participants than that over its life (a
// test binary) would make the later ones undiscoverable. So pick the lowest
// id whose two unicast ports (discovery and user data) are free now, as newer
// Fast DDS versions do. A race with another process starting at the same
// moment is harmless: Fast DDS then moves to the next free port itself.
// Fast DDS also refuses an id that a participant of this process holds on any
// domain ("RTPSParticipant with the same ID already exists"), so ids this
// process holds are skipped too (ffteleop-netem has one participant on each
// of two domains). -1 (Fast DDS's choice) when none in range is free.
std::mutex held_ids_mutex;
std::set<std::int32_t> held_ids;  // by live participants of this process

std::int32_t lowest_free_participant_id(const fdds::DomainParticipantQos& qos, int domain_id) {
  std::uint32_t range = 4;  // Fast DDS's default maxInitialPeersRange
  for (const auto& transport : qos.transport().user_transports) {
    if (const auto* udp = dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(
            transport.get())) {
      range = udp->maxInitialPeersRange;
      break;
    }
  }
  const auto& port = qos.wire_protocol().port;
  const auto domain = static_cast<std::uint32_t>(domain_id);
  std::lock_guard lock(held_ids_mutex);
  for (std::uint32_t id = 0; id < range; ++id) {
    if (held_ids.count(static_cast<std::int32_t>(id)) != 0) continue;
    const std::uint32_t base =
        port.portBase + port.domainIDGain * domain + port.participantIDGain * id;
    if (udp_port_free_on_loopback(base + port.offsetd1) &&
        udp_port_free_on_loopback(base + port.offsetd3)) {
      return static_cast<std::int32_t>(id);
    }
  }
  return -1;
}

}  // namespace

std::string default_profiles_file() {
  if (const char* env = std::getenv("FFTELEOP_DDS_PROFILES"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed =
        exe.parent_path().parent_path() / "share" / "ffteleop" / "dds" / "ffteleop_profiles.xml";
    if (std::filesystem::is_regular_file(installed, ec)) return installed.string();
  }
  return FFTELEOP_SOURCE_DIR "/deploy/dds/ffteleop_profiles.xml";
}

namespace detail {

ParticipantCore::~ParticipantCore() {
  if (participant == nullptr) return;
  // Endpoints have deleted their writers and readers before releasing this
  // core; what is left is ours.
  participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  std::lock_guard lock(held_ids_mutex);
  held_ids.erase(participant_id);
}

}  // namespace detail

Participant::Participant(const ParticipantOptions& options)
    : core_(std::make_shared<detail::ParticipantCore>()) {
  core_->profiles_file =
      options.profiles_file.empty() ? default_profiles_file() : options.profiles_file;
  core_->domain_id = options.domain_id;
  const std::string& file = core_->profiles_file;

  if (options.domain_id < 0 || options.domain_id > kMaxDomainId) {
    throw DdsError("DDS domain id " + std::to_string(options.domain_id) + ": must be in 0.." +
                   std::to_string(kMaxDomainId));
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw DdsError(where(file) + ": no such file");
  }

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Loading the same file again (a second Participant) is harmless: Fast DDS
  // remembers the files it has parsed.
  if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(where(file) + ": not a valid Fast DDS XML profile file (see Fast DDS's log)");
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.participant_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError(where(file) + ": no participant profile '" + options.participant_profile + "'");
  }
  if (!options.name.empty()) qos.name(options.name);
  if (qos.wire_protocol().participant_id < 0) {
    qos.wire_protocol().participant_id = lowest_free_participant_id(qos, options.domain_id);
  }

  core_->participant = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain_id),
                                                   qos, nullptr, fdds::StatusMask::none());
  if (core_->participant != nullptr) {
    core_->participant_id = core_->participant->get_qos().wire_protocol().participant_id;
    std::lock_guard lock(held_ids_mutex);
    held_ids.insert(core_->participant_id);
  }
  if (core_->participant == nullptr) {
    throw DdsError(where(file) + ": participant profile '" + options.participant_profile +
                   "' refused by Fast DDS on domain " + std::to_string(options.domain_id) +
                   " (see Fast DDS's log)");
  }

  fdds::TypeSupport command_type(new ffteleop::msg::ForceCommandPubSubType());
  fdds::TypeSupport state_type(new ffteleop::msg::SlaveStatePubSubType());
  if (command_type.register_type(core_->participant) != ReturnCode_t::RETCODE_OK ||
      state_type.register_type(core_->participant) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(where(file) + ": cannot register the ffteleop DDS types");
  }
  core_->command_topic = core_->participant->create_topic(
      detail::kCommandTopic, command_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  core_->state_topic = core_->participant->create_topic(
      detail::kStateTopic, state_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  core_->publisher = core_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  core_->subscriber = core_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (core_->command_topic == nullptr || core_->state_topic == nullptr ||
      core_->publisher == nullptr || core_->subscriber == nullptr) {
    throw DdsError(where(file) + ": cannot create the ffteleop topics, publisher or subscriber");
  }
}

Participant::~Participant() = default;

int Participant::domain_id() const { return core_->domain_id; }

const std::string& Participant::profiles_file() const { return core_->profiles_file; }

}  // namespace ffteleop::dds
