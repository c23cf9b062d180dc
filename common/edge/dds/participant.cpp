#include "common/edge/dds/participant.hpp"

#include <arpa/inet.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>

#include "common/edge/dds/participant_core.hpp"
#include "idl/dds/ffteleopPubSubTypes.h"

#ifndef FFTELEOP_SOURCE_DIR
#error "FFTELEOP_SOURCE_DIR must be defined (common/edge/dds/CMakeLists.txt)"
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

namespace rtps = eprosima::fastrtps::rtps;

rtps::Locator_t udpv4_locator(const std::string& address, std::uint32_t port) {
  rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(locator, address);
  locator.port = port;
  return locator;
}

// The profile's UDPv4 transport (a copy: the profile keeps its own).
eprosima::fastdds::rtps::UDPv4TransportDescriptor* own_udp_transport(
    fdds::DomainParticipantQos& qos) {
  for (auto& transport : qos.transport().user_transports) {
    if (const auto* udp = dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(
            transport.get())) {
      auto copy = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(*udp);
      transport = copy;
      return copy.get();
    }
  }
  return nullptr;
}

// NetworkOptions over the profile's QoS (README "Two hosts").
void apply_network(const NetworkOptions& n, int domain_id, fdds::DomainParticipantQos& qos,
                   const std::string& file, const std::string& profile) {
  if (const auto problem = find_problem(n)) throw DdsError(*problem);
  auto* udp = own_udp_transport(qos);
  if (!n.interfaces.empty()) {
    if (udp == nullptr) {
      throw DdsError(where(file) + ": participant profile '" + profile +
                     "' has no UDPv4 transport to restrict to --interface");
    }
    udp->interfaceWhiteList = n.interfaces;
    // Fast DDS sends to a locator of this host over loopback: without it, a
    // discovery server or netem on the same host would be unreachable.
    if (std::find(n.interfaces.begin(), n.interfaces.end(), "127.0.0.1") == n.interfaces.end()) {
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
    }
  }
  auto& builtin = qos.wire_protocol().builtin;
  if (n.discovery == Discovery::kUnicast) {
    // The well-known discovery ports of participant ids 0 .. range-1 on each
    // peer, as Fast DDS expands an initial peer without a port.
    const std::uint32_t range = udp != nullptr ? udp->maxInitialPeersRange : 4;
    const auto& port = qos.wire_protocol().port;
    for (const std::string& peer : n.peers) {
      for (std::uint32_t id = 0; id < range; ++id) {
        builtin.initialPeersList.push_back(udpv4_locator(
            peer, port.portBase + port.domainIDGain * static_cast<std::uint32_t>(domain_id) +
                      port.offsetd1 + port.participantIDGain * id));
      }
    }
  }
  if (n.discovery == Discovery::kServer) {
    builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    rtps::RemoteServerAttributes server;
    rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);  // `fastdds discovery -i 0`
    server.metatrafficUnicastLocatorList.push_back(
        udpv4_locator(n.server_address, static_cast<std::uint32_t>(n.server_port)));
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
  if (!n.secure_dir.empty()) {
    const std::string dir =
        "file://" + std::filesystem::absolute(n.secure_dir).lexically_normal().string() + "/";
    auto& properties = qos.properties().properties();
    const std::pair<const char*, std::string> security[] = {
        {"dds.sec.auth.plugin", "builtin.PKI-DH"},
        {"dds.sec.auth.builtin.PKI-DH.identity_ca", dir + "ca.crt"},
        {"dds.sec.auth.builtin.PKI-DH.identity_certificate", dir + n.identity + ".crt"},
        {"dds.sec.auth.builtin.PKI-DH.private_key", dir + n.identity + ".key"},
        {"dds.sec.access.plugin", "builtin.Access-Permissions"},
        {"dds.sec.access.builtin.Access-Permissions.permissions_ca", dir + "ca.crt"},
        {"dds.sec.access.builtin.Access-Permissions.governance", dir + "governance.p7s"},
        {"dds.sec.access.builtin.Access-Permissions.permissions",
         dir + "permissions-" + n.identity + ".p7s"},
        {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
    };
    for (const auto& [name, value] : security) properties.emplace_back(name, value);
  }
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

fdds::Topic* operator_force_topic(ParticipantCore& core) {
  std::lock_guard lock(core.operator_force_topic_mutex);
  if (core.operator_force_topic != nullptr) return core.operator_force_topic;
  fdds::TypeSupport type(new ffteleop::msg::OperatorForcePubSubType());
  if (type.register_type(core.participant) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(where(core.profiles_file) + ": cannot register the DDS type OperatorForce");
  }
  core.operator_force_topic = core.participant->create_topic(
      kOperatorForceTopic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (core.operator_force_topic == nullptr) {
    throw DdsError(where(core.profiles_file) + ": cannot create the topic " +
                   std::string(kOperatorForceTopic));
  }
  return core.operator_force_topic;
}

fdds::Topic* netem_stats_topic(ParticipantCore& core) {
  std::lock_guard lock(core.netem_stats_topic_mutex);
  if (core.netem_stats_topic != nullptr) return core.netem_stats_topic;
  fdds::TypeSupport type(new ffteleop::msg::NetemStatsPubSubType());
  if (type.register_type(core.participant) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(where(core.profiles_file) + ": cannot register the DDS type NetemStats");
  }
  core.netem_stats_topic = core.participant->create_topic(kNetemStatsTopic, type.get_type_name(),
                                                          fdds::TOPIC_QOS_DEFAULT);
  if (core.netem_stats_topic == nullptr) {
    throw DdsError(where(core.profiles_file) + ": cannot create the topic " +
                   std::string(kNetemStatsTopic));
  }
  return core.netem_stats_topic;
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
  const std::string profile = options.participant_profile.empty()
                                  ? std::string(participant_profile_for(options.network.discovery))
                                  : options.participant_profile;
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(where(file) + ": no participant profile '" + profile + "'");
  }
  if (!options.name.empty()) qos.name(options.name);
  apply_network(options.network, options.domain_id, qos, file, profile);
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
    throw DdsError(where(file) + ": participant profile '" + profile +
                   "' refused by Fast DDS on domain " + std::to_string(options.domain_id) +
                   (options.network.secure_dir.empty()
                        ? std::string()
                        : " with DDS Security from " + options.network.secure_dir + " (identity '" +
                              options.network.identity + "')") +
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
  // A discovery server introduces every client to every other, whatever its
  // domain, so a writer on netem's master side would also match the slave's
  // reader and bypass netem. A partition per domain keeps domains apart.
  fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (options.network.discovery == Discovery::kServer) {
    const std::string partition = server_partition(options.domain_id);
    publisher_qos.partition().push_back(partition.c_str());
    subscriber_qos.partition().push_back(partition.c_str());
  }
  core_->publisher = core_->participant->create_publisher(publisher_qos);
  core_->subscriber = core_->participant->create_subscriber(subscriber_qos);
  if (core_->command_topic == nullptr || core_->state_topic == nullptr ||
      core_->publisher == nullptr || core_->subscriber == nullptr) {
    throw DdsError(where(file) + ": cannot create the ffteleop topics, publisher or subscriber");
  }
}

Participant::~Participant() = default;

int Participant::domain_id() const { return core_->domain_id; }

const std::string& Participant::profiles_file() const { return core_->profiles_file; }

}  // namespace ffteleop::dds
