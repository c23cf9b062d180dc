// How a participant reaches its peers: on this host only, or across a real
// network by multicast, unicast peers or a Fast DDS discovery server, on
// chosen interfaces, optionally with DDS Security. Plain data, no Fast DDS:
// command-line parsing (common/edge/cli) fills it, common/edge/dds applies it to the
// participant profile of deploy/dds/ffteleop_profiles.xml it names.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ffteleop::dds {

enum class Discovery {
  kLoopback,   // this host only: UDPv4 on 127.0.0.1, unicast discovery (the default)
  kMulticast,  // SPDP multicast on the chosen interfaces (RTPS default on a LAN)
  kUnicast,    // announcements to the --peer hosts only (no multicast)
  kServer,     // client of a Fast DDS discovery server (`fastdds discovery`)
};

std::string_view discovery_name(Discovery d);  // "loopback", "multicast", ...
std::optional<Discovery> parse_discovery(std::string_view name);

// The participant profile in ffteleop_profiles.xml for each mode.
std::string_view participant_profile_for(Discovery d);

struct NetworkOptions {
  Discovery discovery = Discovery::kLoopback;
  // IPv4 addresses of the interfaces DDS may use (the UDPv4 transport's
  // whitelist, 127.0.0.1 always added: Fast DDS reaches participants of its
  // own host over loopback); empty: every interface (loopback mode: 127.0.0.1).
  std::vector<std::string> interfaces;
  // kUnicast: the IPv4 addresses of the other hosts.
  std::vector<std::string> peers;
  // kServer: the discovery server's IPv4 address and UDP port (server id 0,
  // e.g. `fastdds discovery -i 0 -l 10.0.0.1 -p 11811`).
  std::string server_address;
  int server_port = 11811;
  // DDS Security material (deploy/security/make-pki.sh); empty: off.
  std::string secure_dir;
  // The identity within secure_dir: <identity>.crt, <identity>.key and
  // permissions-<identity>.p7s. Usually the program's role.
  std::string identity;
};

// With a discovery server, domains do not separate participants: the
// endpoints of domain N are put in this DDS partition ("ffteleop-domain-N"),
// which other DDS tools must then use too.
std::string server_partition(int domain_id);

// Checks the combination (addresses are IPv4, peers only with unicast, ...);
// returns the first problem, phrased for the command line, or nullopt.
std::optional<std::string> find_problem(const NetworkOptions& network);

// Without DDS Security, anyone on the network can read the commands and
// states, and send their own. When `network` lets DDS traffic leave this host
// (a discovery mode other than loopback, on some interface outside
// 127.0.0.0/8) and no --secure DIR is set, the warning to print, e.g. "DDS
// traffic on 10.0.0.2 is not authenticated or encrypted; use --secure DIR"
// ("on every interface" when no --interface restricts it); else nullopt.
std::optional<std::string> unsecured_traffic_warning(const NetworkOptions& network);

}  // namespace ffteleop::dds
