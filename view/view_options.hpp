// ffteleop-view's command line (docs/view.md): the domains it reads, where it
// serves, the page it serves, and the DDS network options every live program
// takes (common/edge/cli/network_cli.hpp; --secure uses the `view` identity).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "common/edge/dds/network_options.hpp"

namespace ffteleop::view {

struct ViewOptions {
  int domain = 0;                   // master side, or the only domain
  std::optional<int> slave_domain;  // set: ffteleop-netem between the two
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8765;  // 0: ephemeral
  std::string web_root;       // holds index.html (checked)
  double duration_s = 0.0;    // 0: until SIGINT/SIGTERM
  std::string stats_json_path;
  std::string dds_profiles;                   // empty: the installed/source default
  std::size_t client_queue_bytes = 4u << 20;  // per client (docs/view.md, "Server")
  std::size_t max_clients = 256;
  dds::NetworkOptions network;

  // False after --help/--version (printed). Throws
  // boost::program_options::error for a bad value, naming the option.
  bool parse(int argc, char** argv);
};

// <dir of the executable>/../share/ffteleop/web (where the build and the
// install put the page).
std::string default_web_root();

// Why `dir` cannot serve as the web root (no index.html in it), phrased for
// the command line, or nullopt.
std::optional<std::string> web_root_problem(const std::string& dir);

// Why `address` cannot be given to --bind (not a numeric IPv4/IPv6 address),
// or nullopt.
std::optional<std::string> bind_problem(const std::string& address);

// True for 127.0.0.0/8 and ::1.
bool is_loopback(const std::string& address);

// "http://127.0.0.1:8765/" ("[::1]" for IPv6) and the ready line printed on
// stdout: "ffteleop-view: http://ADDR:PORT/ (Foxglove WebSocket ws://ADDR:PORT)".
std::string ready_line(const std::string& address, std::uint16_t port);

}  // namespace ffteleop::view
