// The DDS network options every live program takes (master, slave, netem):
//   --discovery loopback|multicast|unicast|server, --interface ADDRESS...,
//   --peer ADDRESS..., --discovery-server ADDRESS[:PORT], --secure DIR,
//   --identity NAME
// README "Two hosts" and deploy/dds/ffteleop_profiles.xml explain the modes.
#pragma once

#include <boost/program_options.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "common/edge/dds/network_options.hpp"

namespace ffteleop {

class NetworkCli {
 public:
  // `role` names the default identity under --secure (master, slave, netem).
  void add_to(boost::program_options::options_description& options, const std::string& role);

  // After notify(): the mode implied when --discovery is not given (--peer:
  // unicast, --discovery-server: server, --interface: multicast, else
  // loopback), checked. Throws boost::program_options::error. When the
  // traffic may leave this host without --secure, writes one line to
  // `warnings` (null: none), "ffteleop-<role>: warning: DDS traffic on
  // <interfaces> is not authenticated or encrypted; use --secure DIR"
  // (dds::unsecured_traffic_warning()).
  dds::NetworkOptions resolve(std::ostream* warnings = &std::cerr) const;

 private:
  std::string role_;
  std::string discovery_;
  std::vector<std::string> interfaces_;
  std::vector<std::string> peers_;
  std::string server_;
  std::string secure_dir_;
  std::string identity_;
};

}  // namespace ffteleop
