#include "common/edge/dds/network_options.hpp"

#include <arpa/inet.h>

#include <filesystem>

namespace ffteleop::dds {

namespace {

bool is_ipv4(const std::string& text) {
  in_addr addr{};
  return inet_pton(AF_INET, text.c_str(), &addr) == 1;
}

// 127.0.0.0/8: traffic that never leaves the host.
bool is_loopback_ipv4(const std::string& text) {
  in_addr addr{};
  return inet_pton(AF_INET, text.c_str(), &addr) == 1 && (ntohl(addr.s_addr) >> 24) == 127;
}

}  // namespace

std::string_view discovery_name(Discovery d) {
  switch (d) {
    case Discovery::kLoopback:
      return "loopback";
    case Discovery::kMulticast:
      return "multicast";
    case Discovery::kUnicast:
      return "unicast";
    case Discovery::kServer:
      return "server";
  }
  return "?";
}

std::optional<Discovery> parse_discovery(std::string_view name) {
  for (Discovery d :
       {Discovery::kLoopback, Discovery::kMulticast, Discovery::kUnicast, Discovery::kServer}) {
    if (name == discovery_name(d)) return d;
  }
  return std::nullopt;
}

std::string_view participant_profile_for(Discovery d) {
  switch (d) {
    case Discovery::kLoopback:
      return "ffteleop_participant_loopback";
    case Discovery::kMulticast:
      return "ffteleop_participant_multicast";
    case Discovery::kUnicast:
      return "ffteleop_participant_unicast";
    case Discovery::kServer:
      return "ffteleop_participant_discovery_client";
  }
  return "";
}

std::string server_partition(int domain_id) {
  return "ffteleop-domain-" + std::to_string(domain_id);
}

std::optional<std::string> find_problem(const NetworkOptions& n) {
  for (const std::string& a : n.interfaces) {
    if (!is_ipv4(a)) return "--interface " + a + ": expected an IPv4 address, e.g. 10.0.0.2";
  }
  for (const std::string& a : n.peers) {
    if (!is_ipv4(a)) return "--peer " + a + ": expected an IPv4 address, e.g. 10.0.0.1";
  }
  if (n.discovery == Discovery::kLoopback && !n.interfaces.empty()) {
    return "--interface: loopback discovery uses 127.0.0.1 only; choose --discovery multicast, "
           "unicast or server";
  }
  if (n.discovery == Discovery::kUnicast && n.peers.empty()) {
    return "--discovery unicast: give the other hosts with --peer ADDRESS";
  }
  if (n.discovery != Discovery::kUnicast && !n.peers.empty()) {
    return "--peer: only with --discovery unicast";
  }
  if (n.discovery == Discovery::kServer && !is_ipv4(n.server_address)) {
    return "--discovery server: give --discovery-server ADDRESS[:PORT] (IPv4), got '" +
           n.server_address + "'";
  }
  if (n.discovery != Discovery::kServer && !n.server_address.empty()) {
    return "--discovery-server: only with --discovery server";
  }
  if (n.server_port < 1 || n.server_port > 65535) {
    return "--discovery-server port " + std::to_string(n.server_port) + ": must be in 1..65535";
  }
  if (!n.secure_dir.empty()) {
    if (n.identity.empty()) return "--secure: no identity given (--identity NAME)";
    for (const std::string& file :
         {std::string("ca.crt"), std::string("governance.p7s"), n.identity + ".crt",
          n.identity + ".key", "permissions-" + n.identity + ".p7s"}) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(std::filesystem::path(n.secure_dir) / file, ec)) {
        return "--secure " + n.secure_dir + ": no " + file +
               " (make it with deploy/security/make-pki.sh " + n.secure_dir + ")";
      }
    }
  }
  return std::nullopt;
}

std::optional<std::string> unsecured_traffic_warning(const NetworkOptions& n) {
  if (n.discovery == Discovery::kLoopback || !n.secure_dir.empty()) return std::nullopt;
  std::string where;
  for (const std::string& a : n.interfaces) {
    if (is_loopback_ipv4(a)) continue;
    where += (where.empty() ? "" : ", ") + a;
  }
  // Interfaces given, all of them loopback: nothing leaves the host.
  if (where.empty() && !n.interfaces.empty()) return std::nullopt;
  if (where.empty()) where = "every interface";
  return "DDS traffic on " + where + " is not authenticated or encrypted; use --secure DIR";
}

}  // namespace ffteleop::dds
