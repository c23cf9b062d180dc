#include "view/view_options.hpp"

#include <boost/asio/ip/address.hpp>
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <system_error>

#include "common/edge/cli/network_cli.hpp"
#include "common/edge/cli/program_options.hpp"

namespace ffteleop::view {

namespace po = boost::program_options;

namespace {

// Fast DDS maps domain ids to UDP ports; above 232 the ports overflow.
constexpr int kMaxDomain = 232;

void check_domain(const char* option, int domain) {
  if (domain < 0 || domain > kMaxDomain) {
    throw po::error(std::string(option) + " " + std::to_string(domain) + ": expected 0.." +
                    std::to_string(kMaxDomain));
  }
}

}  // namespace

bool ViewOptions::parse(int argc, char** argv) {
  int port_value = port;
  long queue_kib = static_cast<long>(client_queue_bytes >> 10);
  long max_clients_value = static_cast<long>(max_clients);
  int slave_domain_value = -1;
  NetworkCli network_cli;
  po::options_description options(
      "Usage: ffteleop-view [options]\n\n"
      "Reads ffteleop/command and ffteleop/state from DDS (never writes) and serves them on\n"
      "one port: a web page at http://ADDR:PORT/ and the Foxglove WebSocket protocol\n"
      "(foxglove.websocket.v1) at ws://ADDR:PORT, e.g. for Foxglove Studio. With netem\n"
      "between master and slave:\n"
      "  ffteleop-view --domain 0 --slave-domain 1\n"
      "Channels: /master/command /master/state /slave/command /slave/state (one domain:\n"
      "/command /state), /link (measured delays), /netem/stats (docs/view.md).\n"
      "SIGINT and SIGTERM stop it.\n\nOptions");
  options.add_options()("domain", po::value(&domain)->default_value(domain),
                        "DDS domain of the master side (or the only domain)")(
      "slave-domain", po::value(&slave_domain_value),
      "DDS domain of the slave side, when ffteleop-netem is between (default: none)")(
      "port", po::value(&port_value)->default_value(port_value),
      "TCP port for HTTP and WebSocket (0: an ephemeral port, printed when ready)")(
      "bind", po::value(&bind_address)->default_value(bind_address),
      "IP address to listen on (0.0.0.0: every interface; the streams are then readable by "
      "anyone who reaches it)")(
      "web-root", po::value(&web_root),
      "directory of the web page (default: <exe dir>/../share/ffteleop/web)")(
      "duration", po::value(&duration_s)->default_value(duration_s),
      "stop after this many seconds (0: until SIGINT/SIGTERM)")(
      "stats-json", po::value(&stats_json_path),
      "write the counters (per channel, server) as JSON here at exit")(
      "client-queue-kib", po::value(&queue_kib)->default_value(queue_kib),
      "what may wait for one client, KiB (64..1048576); beyond it that client's newest "
      "messages are dropped and counted")(
      "max-clients", po::value(&max_clients_value)->default_value(max_clients_value),
      "clients served at once (1..4096); more are refused with HTTP 503")(
      "dds-profiles", po::value(&dds_profiles),
      "Fast DDS XML profiles file (default: deploy/dds/ffteleop_profiles.xml)");
  network_cli.add_to(options, "view");
  po::variables_map vm;
  if (!parse_command_line(argc, argv, options, "ffteleop-view", vm)) return false;

  check_domain("--domain", domain);
  if (vm.count("slave-domain")) {
    check_domain("--slave-domain", slave_domain_value);
    if (slave_domain_value == domain) {
      throw po::error("--slave-domain must differ from --domain (both " + std::to_string(domain) +
                      "); leave it out when master and slave share one domain");
    }
    slave_domain = slave_domain_value;
  }
  if (port_value < 0 || port_value > 65535) {
    throw po::error("--port " + std::to_string(port_value) + ": expected 0..65535");
  }
  port = static_cast<std::uint16_t>(port_value);
  if (const auto problem = bind_problem(bind_address)) throw po::error(*problem);
  if (duration_s < 0) throw po::error("--duration must be >= 0");
  if (queue_kib < 64 || queue_kib > 1048576) {
    throw po::error("--client-queue-kib " + std::to_string(queue_kib) + ": expected 64..1048576");
  }
  client_queue_bytes = static_cast<std::size_t>(queue_kib) << 10;
  if (max_clients_value < 1 || max_clients_value > 4096) {
    throw po::error("--max-clients " + std::to_string(max_clients_value) + ": expected 1..4096");
  }
  max_clients = static_cast<std::size_t>(max_clients_value);
  if (web_root.empty()) web_root = default_web_root();
  if (const auto problem = web_root_problem(web_root)) throw po::error(*problem);
  network = network_cli.resolve();
  if (!is_loopback(bind_address)) {
    std::cerr << "ffteleop-view: warning: serving on " << bind_address
              << ": anyone who reaches it can read the streams (no authentication)" << std::endl;
  }
  return true;
}

std::string default_web_root() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "share/ffteleop/web";
  return (exe.parent_path().parent_path() / "share" / "ffteleop" / "web").string();
}

std::optional<std::string> web_root_problem(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::path index = std::filesystem::path(dir) / "index.html";
  if (std::filesystem::is_regular_file(index, ec)) return std::nullopt;
  return "--web-root " + dir + ": no " + index.string() +
         " (deploy/build.sh builds and copies the page to build/share/ffteleop/web; or give "
         "--web-root)";
}

std::optional<std::string> bind_problem(const std::string& address) {
  boost::system::error_code ec;
  boost::asio::ip::make_address(address, ec);
  if (!ec) return std::nullopt;
  return "--bind " + address +
         ": not an IP address (e.g. 127.0.0.1, the default, or 0.0.0.0 for every interface)";
}

bool is_loopback(const std::string& address) {
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

std::string ready_line(const std::string& address, std::uint16_t port) {
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(address, ec);
  const std::string host = (!ec && a.is_v6()) ? "[" + address + "]" : address;
  const std::string hp = host + ":" + std::to_string(port);
  return "ffteleop-view: http://" + hp + "/ (Foxglove WebSocket ws://" + hp + ")";
}

}  // namespace ffteleop::view
