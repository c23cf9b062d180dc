// The view's server: one TCP port serving the built-in web page over HTTP and
// the Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1) to any
// number of read-only clients (docs/view.md).
//
// Threads: the server runs on the io_context it is given (one thread, not a
// real-time one). publish() may be called from any thread, typically a DDS
// listener: it never blocks on a client. Every client has a bounded queue;
// when it is full the client's newest messages are dropped and counted.
#pragma once

#include <boost/asio/io_context.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "view/server/channel.hpp"

namespace ffteleop::view {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";  // loopback unless the user asks otherwise
  std::uint16_t port = 8765;               // 0: an ephemeral port (see port())
  // Directory of the web page (index.html and what it loads). Its files are
  // read once, at construction, into memory; only those paths are served.
  std::string web_root;
  std::size_t client_queue_bytes = 4u << 20;  // per client, bytes waiting to be written
  std::size_t max_clients = 256;              // more are refused with HTTP 503
  std::string server_name = "ffteleop-view";
};

struct ServerStats {
  std::uint64_t clients_connected = 0;   // now
  std::uint64_t clients_total = 0;       // accepted since start
  std::uint64_t clients_refused = 0;     // over max_clients, or not a valid upgrade
  std::uint64_t messages_published = 0;  // publish() calls
  std::uint64_t messages_sent = 0;       // message frames handed to clients' sockets
  std::uint64_t messages_dropped = 0;    // frames a full client queue refused
  std::uint64_t protocol_errors = 0;     // malformed or unknown client requests
  std::uint64_t http_requests = 0;
};

class FoxgloveServer {
 public:
  // Binds and starts accepting on `io`. Throws std::runtime_error naming the
  // address and the reason when it cannot bind or a web file cannot be read.
  FoxgloveServer(boost::asio::io_context& io, const ServerOptions& options,
                 std::vector<ChannelSpec> channels);
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  std::uint16_t port() const;  // the bound port

  // Thread-safe and non-blocking: hands one message of `channel` (log time =
  // the sample's own stamp, ns since the epoch) to every client subscribed.
  void publish(ChannelId channel, std::uint64_t log_time_ns, std::string_view payload);

  ServerStats stats() const;  // any thread

  // Closes the acceptor and every client; the io_context can then run out.
  void stop();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace ffteleop::view
