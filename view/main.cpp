// ffteleop-view: a read-only watcher of the live system (docs/view.md). It
// joins the master-side DDS domain (and, with --slave-domain, the slave-side
// one) as a reader only and serves what it reads on ONE port: the built-in
// web page over HTTP and the Foxglove WebSocket protocol.
//
// Threads: main runs the Boost.Asio io_context of the server (accepting,
// writing to clients), the signals and the --duration timer; Fast DDS's
// receive threads take, serialize and publish each sample (publish() never
// blocks). A plain process: no real-time scheduling, no memory locking.
//
// Start-up order: the server binds first (a port in use fails at once, before
// any DDS traffic); then the participants; then the ready line on stdout.
// SIGINT/SIGTERM: the DDS callbacks stop publishing, the server closes every
// client, the participants are deleted, --stats-json is written, exit 0.
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <csignal>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>

#include "common/edge/live/loop_program.hpp"
#include "common/edge/rt/realtime.hpp"
#include "view/channels.hpp"
#include "view/dds_sources.hpp"
#include "view/server/foxglove_server.hpp"
#include "view/stats_json.hpp"
#include "view/view_options.hpp"

namespace ffteleop::view {
namespace {

namespace asio = boost::asio;

int run(int argc, char** argv) {
  ViewOptions options;
  if (!options.parse(argc, argv)) return 0;

  asio::io_context io(1);
  // Before anything slow: a signal from now on is handled, not fatal.
  asio::signal_set signals(io, SIGINT, SIGTERM);

  ServerOptions server_options;
  server_options.bind_address = options.bind_address;
  server_options.port = options.port;
  server_options.web_root = options.web_root;
  server_options.client_queue_bytes = options.client_queue_bytes;
  server_options.max_clients = options.max_clients;
  FoxgloveServer server(io, server_options, make_channel_specs(options.slave_domain.has_value()));

  auto sources = std::make_unique<DdsSources>(
      SourceOptions{options.domain, options.slave_domain, options.dds_profiles, options.network},
      server);

  const std::int64_t start_ns = rt::monotonic_ns();
  int stop_signal = 0;
  asio::steady_timer end_timer(io);
  bool stopping = false;
  // /batch every kBatchPeriodMs, on this thread (docs/view.md "Channels").
  asio::steady_timer batch_timer(io);
  std::function<void()> arm_batch = [&] {
    batch_timer.expires_at(batch_timer.expiry() +
                           std::chrono::milliseconds(DdsSources::kBatchPeriodMs));
    batch_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec) return;
      sources->flush_batch();
      arm_batch();
    });
  };
  batch_timer.expires_after(std::chrono::milliseconds(0));
  arm_batch();
  const auto stop = [&] {
    if (stopping) return;
    stopping = true;
    signals.cancel();
    end_timer.cancel();
    batch_timer.cancel();
    sources->stop();  // no publish() after this
    server.stop();
  };
  signals.async_wait([&](const boost::system::error_code& ec, int signal) {
    if (ec) return;
    stop_signal = signal;
    stop();
  });
  if (options.duration_s > 0) {
    end_timer.expires_after(
        std::chrono::milliseconds(static_cast<std::int64_t>(options.duration_s * 1000)));
    end_timer.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) stop();
    });
  }

  std::cout << ready_line(options.bind_address, server.port()) << std::endl;
  while (!stopping && io.run_one() > 0) {
  }
  stop();  // if io ran out by itself
  // The server closes its clients; never wait long for them.
  if (io.stopped()) io.restart();
  io.run_for(std::chrono::seconds(2));

  const double run_s = static_cast<double>(rt::monotonic_ns() - start_ns) * 1e-9;
  const std::vector<ChannelCount> counts = sources->counts();
  sources.reset();  // readers and participants deleted: we leave the domains
  std::cerr << "ffteleop-view: stopped after " << run_s << " s";
  for (const ChannelCount& c : counts) std::cerr << "; " << c.topic << " " << c.received;
  std::cerr << std::endl;
  if (!options.stats_json_path.empty()) {
    std::ofstream json(options.stats_json_path);
    json << stats_json(counts, server.stats(), stop_signal, run_s) << "\n";
    json.close();
    if (!json) {
      std::cerr << "ffteleop-view: cannot write " << options.stats_json_path << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace
}  // namespace ffteleop::view

int main(int argc, char** argv) {
  return ffteleop::live::program_main("ffteleop-view", argc, argv, ffteleop::view::run);
}
