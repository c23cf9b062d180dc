// The warning for DDS traffic that leaves the host unauthenticated
// (dds::unsecured_traffic_warning) and the one line NetworkCli::resolve()
// prints for it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/edge/cli/network_cli.hpp"
#include "common/edge/dds/network_options.hpp"

namespace ffteleop {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;

dds::NetworkOptions with(dds::Discovery discovery, std::vector<std::string> interfaces = {},
                         std::vector<std::string> peers = {}) {
  dds::NetworkOptions n;
  n.discovery = discovery;
  n.interfaces = std::move(interfaces);
  n.peers = std::move(peers);
  if (discovery == dds::Discovery::kServer) n.server_address = "10.0.0.1";
  return n;
}

constexpr const char* kTail = " is not authenticated or encrypted; use --secure DIR";

TEST(UnsecuredTrafficWarning, LoopbackNeedsNone) {
  EXPECT_EQ(dds::unsecured_traffic_warning(dds::NetworkOptions{}), std::nullopt);
  EXPECT_EQ(dds::unsecured_traffic_warning(with(dds::Discovery::kLoopback)), std::nullopt);
}

TEST(UnsecuredTrafficWarning, EveryModeThatLeavesTheHostWarnsWithoutSecure) {
  EXPECT_EQ(dds::unsecured_traffic_warning(with(dds::Discovery::kMulticast, {"10.0.0.2"})),
            std::string("DDS traffic on 10.0.0.2") + kTail);
  EXPECT_EQ(dds::unsecured_traffic_warning(with(dds::Discovery::kMulticast)),
            std::string("DDS traffic on every interface") + kTail);
  EXPECT_EQ(dds::unsecured_traffic_warning(with(dds::Discovery::kUnicast, {}, {"10.0.0.1"})),
            std::string("DDS traffic on every interface") + kTail);
  EXPECT_EQ(dds::unsecured_traffic_warning(with(dds::Discovery::kServer, {"192.168.1.5"})),
            std::string("DDS traffic on 192.168.1.5") + kTail);
  // Loopback interfaces among the others are left out of the list.
  EXPECT_EQ(dds::unsecured_traffic_warning(
                with(dds::Discovery::kMulticast, {"127.0.0.1", "10.0.0.2", "10.0.1.2"})),
            std::string("DDS traffic on 10.0.0.2, 10.0.1.2") + kTail);
}

TEST(UnsecuredTrafficWarning, OnlyLoopbackInterfacesOrSecureNeedNone) {
  EXPECT_EQ(dds::unsecured_traffic_warning(with(dds::Discovery::kMulticast, {"127.0.0.1"})),
            std::nullopt);
  EXPECT_EQ(dds::unsecured_traffic_warning(
                with(dds::Discovery::kUnicast, {"127.0.0.1", "127.0.1.1"}, {"127.0.0.1"})),
            std::nullopt);
  dds::NetworkOptions secure = with(dds::Discovery::kMulticast, {"10.0.0.2"});
  secure.secure_dir = "pki";
  secure.identity = "slave";
  EXPECT_EQ(dds::unsecured_traffic_warning(secure), std::nullopt);
}

// What a program prints: one line naming the program's role.
std::string warnings_of(std::vector<const char*> args) {
  po::options_description options;
  NetworkCli cli;
  cli.add_to(options, "slave");
  args.insert(args.begin(), "prog");
  po::variables_map vm;
  po::store(po::parse_command_line(static_cast<int>(args.size()), args.data(), options), vm);
  po::notify(vm);
  std::ostringstream out;
  cli.resolve(&out);
  return out.str();
}

TEST(UnsecuredTrafficWarning, ResolvePrintsOneLineForTheRole) {
  EXPECT_EQ(warnings_of({}), "");
  EXPECT_EQ(warnings_of({"--interface", "10.0.0.2"}),
            std::string("ffteleop-slave: warning: DDS traffic on 10.0.0.2") + kTail + "\n");
  EXPECT_EQ(warnings_of({"--peer", "10.0.0.1"}),
            std::string("ffteleop-slave: warning: DDS traffic on every interface") + kTail + "\n");

  // With the material of --secure present, nothing.
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("network_warning_pki." + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* file :
       {"ca.crt", "governance.p7s", "slave.crt", "slave.key", "permissions-slave.p7s"}) {
    std::ofstream(dir / file) << "x";
  }
  const std::string secure = dir.string();
  EXPECT_EQ(warnings_of({"--interface", "10.0.0.2", "--secure", secure.c_str()}), "");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ffteleop
