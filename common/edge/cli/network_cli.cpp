#include "common/edge/cli/network_cli.hpp"

namespace ffteleop {

namespace po = boost::program_options;

void NetworkCli::add_to(po::options_description& options, const std::string& role) {
  role_ = role;
  identity_ = role;
  options.add_options()(
      "discovery", po::value(&discovery_),
      "loopback (this host only, the default) | multicast (a LAN) | unicast (with --peer) | "
      "server (with --discovery-server)")(
      "interface", po::value(&interfaces_)->composing(),
      "IPv4 address of an interface DDS may use (repeat; default every interface); implies "
      "--discovery multicast")("peer", po::value(&peers_)->composing(),
                               "IPv4 address of another host (repeat); implies --discovery "
                               "unicast")(
      "discovery-server", po::value(&server_),
      "ADDRESS[:PORT] of a Fast DDS discovery server, `fastdds discovery -i 0 -l ADDRESS -p "
      "PORT` (port 11811 by default); implies --discovery server")(
      "secure", po::value(&secure_dir_),
      "DDS Security: authenticate, check permissions, encrypt, with the material in DIR "
      "(deploy/security/make-pki.sh)")("identity", po::value(&identity_)->default_value(role),
                                       "the identity in the --secure DIR (NAME.crt, NAME.key, "
                                       "permissions-NAME.p7s)");
}

dds::NetworkOptions NetworkCli::resolve(std::ostream* warnings) const {
  dds::NetworkOptions n;
  if (!discovery_.empty()) {
    const auto mode = dds::parse_discovery(discovery_);
    if (!mode) {
      throw po::error("--discovery " + discovery_ +
                      ": expected loopback, multicast, unicast or server");
    }
    n.discovery = *mode;
  } else if (!peers_.empty()) {
    n.discovery = dds::Discovery::kUnicast;
  } else if (!server_.empty()) {
    n.discovery = dds::Discovery::kServer;
  } else if (!interfaces_.empty()) {
    n.discovery = dds::Discovery::kMulticast;
  }
  n.interfaces = interfaces_;
  n.peers = peers_;
  if (!server_.empty()) {
    const std::size_t colon = server_.rfind(':');
    n.server_address = server_.substr(0, colon);
    if (colon != std::string::npos) {
      const std::string port = server_.substr(colon + 1);
      try {
        std::size_t used = 0;
        n.server_port = std::stoi(port, &used);
        if (used != port.size()) throw std::invalid_argument(port);
      } catch (const std::exception&) {
        throw po::error("--discovery-server " + server_ + ": the port '" + port +
                        "' is not a number");
      }
    }
  }
  n.secure_dir = secure_dir_;
  n.identity = identity_;
  if (const auto problem = dds::find_problem(n)) throw po::error(*problem);
  if (const auto warning = dds::unsecured_traffic_warning(n); warning && warnings != nullptr) {
    *warnings << "ffteleop-" << role_ << ": warning: " << *warning << std::endl;
  }
  return n;
}

}  // namespace ffteleop
