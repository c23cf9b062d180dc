// The live programs' DDS network options (common/edge/cli/network_cli,
// common/edge/dds/network_options): implied modes and every refusal.
#include <gtest/gtest.h>

#include "common/edge/cli/network_cli.hpp"

namespace ffteleop {
namespace {

namespace po = boost::program_options;

dds::NetworkOptions resolve(std::vector<const char*> args) {
  po::options_description options;
  NetworkCli cli;
  cli.add_to(options, "slave");
  args.insert(args.begin(), "prog");
  po::variables_map vm;
  po::store(po::parse_command_line(static_cast<int>(args.size()), args.data(), options), vm);
  po::notify(vm);
  return cli.resolve();
}

std::string error_of(std::vector<const char*> args) {
  try {
    resolve(std::move(args));
  } catch (const po::error& e) {
    return e.what();
  }
  return "";
}

TEST(NetworkCli, TheModeFollowsFromTheOptionsGiven) {
  EXPECT_EQ(resolve({}).discovery, dds::Discovery::kLoopback) << "a plain run stays on this host";
  EXPECT_EQ(resolve({"--interface", "10.0.0.2"}).discovery, dds::Discovery::kMulticast);
  const dds::NetworkOptions unicast = resolve({"--peer", "10.0.0.1", "--peer", "10.0.0.3"});
  EXPECT_EQ(unicast.discovery, dds::Discovery::kUnicast);
  EXPECT_EQ(unicast.peers, (std::vector<std::string>{"10.0.0.1", "10.0.0.3"}));
  const dds::NetworkOptions server = resolve({"--discovery-server", "10.0.0.1:12000"});
  EXPECT_EQ(server.discovery, dds::Discovery::kServer);
  EXPECT_EQ(server.server_address, "10.0.0.1");
  EXPECT_EQ(server.server_port, 12000);
  EXPECT_EQ(resolve({"--discovery-server", "10.0.0.1"}).server_port, 11811);
  EXPECT_EQ(resolve({}).identity, "slave") << "the role is the default identity";
  EXPECT_EQ(dds::participant_profile_for(dds::Discovery::kServer),
            "ffteleop_participant_discovery_client");
  EXPECT_EQ(dds::server_partition(1), "ffteleop-domain-1");
}

TEST(NetworkCli, RefusesWhatCannotWork) {
  EXPECT_EQ(error_of({"--discovery", "broadcast"}),
            "--discovery broadcast: expected loopback, multicast, unicast or server");
  EXPECT_EQ(error_of({"--interface", "eth0"}),
            "--interface eth0: expected an IPv4 address, e.g. 10.0.0.2");
  EXPECT_EQ(error_of({"--discovery", "loopback", "--interface", "10.0.0.2"}),
            "--interface: loopback discovery uses 127.0.0.1 only; choose --discovery multicast, "
            "unicast or server");
  EXPECT_EQ(error_of({"--discovery", "unicast"}),
            "--discovery unicast: give the other hosts with --peer ADDRESS");
  EXPECT_EQ(error_of({"--discovery", "multicast", "--peer", "10.0.0.1"}),
            "--peer: only with --discovery unicast");
  EXPECT_EQ(error_of({"--discovery-server", "10.0.0.1:x"}),
            "--discovery-server 10.0.0.1:x: the port 'x' is not a number");
  EXPECT_EQ(error_of({"--discovery-server", "10.0.0.1:70000"}),
            "--discovery-server port 70000: must be in 1..65535");
  EXPECT_EQ(error_of({"--discovery", "server"}),
            "--discovery server: give --discovery-server ADDRESS[:PORT] (IPv4), got ''");
  EXPECT_EQ(error_of({"--secure", "/nonexistent"}),
            "--secure /nonexistent: no ca.crt (make it with deploy/security/make-pki.sh "
            "/nonexistent)");
}

}  // namespace
}  // namespace ffteleop
