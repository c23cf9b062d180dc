// FoxgloveServer: HTTP (the built-in page) and the Foxglove WebSocket protocol
// v1 on one port, read-only, with a bounded queue per client (docs/view.md,
// "Server").
//
// Everything but publish() and stats() runs on one strand of the io_context:
// the acceptor, every socket and all of the server's bookkeeping. publish()
// copies the payload once into a shared buffer and posts it to the strand;
// there each subscribed client gets a queue entry that points at that buffer
// (plus its own 13-byte frame header), unless its queue is full: then the
// message is dropped for that client alone and counted.
#include "view/server/foxglove_server.hpp"

#include <array>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "ffteleop/version.hpp"
#include "view/server/json.hpp"

namespace ffteleop::view {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Strand = asio::strand<asio::io_context::executor_type>;

// Limits of docs/view.md, "Server".
constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
constexpr std::size_t kMaxClientMessage =
    64 * 1024;  // a larger WebSocket message closes the client
constexpr std::size_t kMaxHttpHeader = 8 * 1024;
constexpr std::size_t kMaxHttpBody = 16 * 1024;
constexpr auto kHttpTimeout = std::chrono::seconds(15);  // per request read, per response write
constexpr std::size_t kMaxHttpConnections = 256;  // not yet upgraded; more are closed at once
// Status messages (and the two greeting messages) may pass a full data queue
// by this much, so that a slow client still learns why it loses messages.
constexpr std::size_t kControlSlack = 256 * 1024;
constexpr auto kDropWarningInterval = std::chrono::seconds(1);
// Messages posted by publish() and not yet handed to the clients' queues.
constexpr std::size_t kMaxPendingPublishBytes = 64u << 20;
constexpr std::size_t kMaxWebFiles = 4096;
constexpr std::uintmax_t kMaxWebBytes = 256u << 20;
constexpr std::size_t kMaxOpInMessage = 64;  // characters of a client's op quoted back
constexpr std::uint8_t kOpMessageData = 0x01;
constexpr std::size_t kFrameHeaderBytes = 1 + 4 + 8;

enum class Level { kInfo = 0, kWarning = 1, kError = 2 };

struct WebFile {
  std::string content;
  std::string content_type;
};

std::string content_type_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".png", "image/png"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
  };
  const auto it = kTypes.find(ext);
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

// Every regular file under `root` (hidden names skipped), keyed by its URL
// path "/a/b.js". Only these are ever served: there is no path to traverse.
std::map<std::string, WebFile> load_web_root(const std::string& root_dir) {
  namespace fs = std::filesystem;
  std::map<std::string, WebFile> files;
  if (root_dir.empty()) return files;
  const fs::path root(root_dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw std::runtime_error("web root " + root_dir + ": not a directory");
  }
  std::uintmax_t total = 0;
  try {
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
         ++it) {
      const std::string name = it->path().filename().string();
      if (!name.empty() && name.front() == '.') {
        if (it->is_directory()) it.disable_recursion_pending();
        continue;
      }
      if (!it->is_regular_file()) continue;
      if (files.size() >= kMaxWebFiles) {
        throw std::runtime_error("web root " + root_dir + ": more than " +
                                 std::to_string(kMaxWebFiles) + " files");
      }
      std::ifstream in(it->path(), std::ios::binary);
      std::ostringstream content;
      content << in.rdbuf();
      if (!in || !content) {
        throw std::runtime_error("web file " + it->path().string() + ": cannot be read");
      }
      WebFile file{content.str(), content_type_of(it->path())};
      total += file.content.size();
      if (total > kMaxWebBytes) {
        throw std::runtime_error("web root " + root_dir + ": more than " +
                                 std::to_string(kMaxWebBytes >> 20) + " MiB of files");
      }
      files.emplace("/" + fs::relative(it->path(), root).generic_string(), std::move(file));
    }
  } catch (const fs::filesystem_error& e) {
    throw std::runtime_error("web root " + root_dir + ": " + e.what());
  }
  return files;
}

std::string endpoint_text(const std::string& address, std::uint16_t port) {
  const bool v6 = address.find(':') != std::string::npos;
  return (v6 ? "[" + address + "]" : address) + ":" + std::to_string(port);
}

std::string status_json(Level level, std::string_view message) {
  std::string out = "{\"op\":\"status\",\"level\":";
  out += std::to_string(static_cast<int>(level));
  out += ",\"message\":";
  json::append_string(out, message);
  out += "}";
  return out;
}

// The client's op name quoted back in a message, cut to a few characters.
std::string quote_op(std::string_view s) {
  std::string out;
  json::append_string(out, s.substr(0, kMaxOpInMessage));  // valid text, even when cut mid-UTF-8
  return out;
}

bool offers_subprotocol(const http::request<http::string_body>& req) {
  const auto range = req.equal_range(http::field::sec_websocket_protocol);
  for (auto it = range.first; it != range.second; ++it) {
    std::string_view list(it->value().data(), it->value().size());
    while (!list.empty()) {
      const std::size_t comma = list.find(',');
      std::string_view token = list.substr(0, comma);
      while (!token.empty() && (token.front() == ' ' || token.front() == '\t')) {
        token.remove_prefix(1);
      }
      while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) {
        token.remove_suffix(1);
      }
      if (token == kSubprotocol) return true;
      if (comma == std::string_view::npos) break;
      list.remove_prefix(comma + 1);
    }
  }
  return false;
}

class Connection {
 public:
  virtual ~Connection() = default;
  virtual void shutdown() = 0;  // on the strand: close the socket now
};

class WsSession;

// The server's state. Owned by FoxgloveServer::Impl and by every pending
// handler, so that it outlives the server object until the io_context has run
// the handlers out.
struct Core : std::enable_shared_from_this<Core> {
  Core(asio::io_context& io, const ServerOptions& opts, std::vector<ChannelSpec> chans)
      : strand(asio::make_strand(io)), options(opts), acceptor(strand), retry_timer(strand) {
    for (auto& channel : chans) {
      if (channel.id == 0) throw std::invalid_argument("channel " + channel.topic + ": id 0");
      if (!channels.emplace(channel.id, std::move(channel)).second) {
        throw std::invalid_argument("channel id " + std::to_string(channel.id) + " used twice");
      }
    }
    files = load_web_root(options.web_root);
    build_greetings();
    bind();
  }

  void build_greetings() {
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    std::string info = "{\"op\":\"serverInfo\",\"name\":";
    json::append_string(info, options.server_name);
    info += ",\"capabilities\":[],\"metadata\":{\"ffteleop_version\":";
    json::append_string(info, kVersion);
    info += "},\"sessionId\":";
    json::append_string(
        info, std::to_string(std::chrono::duration_cast<std::chrono::nanoseconds>(now).count()));
    info += "}";
    server_info = std::make_shared<const std::string>(std::move(info));

    std::string adv = "{\"op\":\"advertise\",\"channels\":[";
    bool first = true;
    for (const auto& [id, channel] : channels) {  // std::map: in id order
      if (!first) adv += ",";
      first = false;
      adv += "{\"id\":" + std::to_string(id) + ",\"topic\":";
      json::append_string(adv, channel.topic);
      adv += ",\"encoding\":";
      json::append_string(adv, channel.encoding);
      adv += ",\"schemaName\":";
      json::append_string(adv, channel.schema_name);
      adv += ",\"schema\":";
      json::append_string(adv, json::base64_encode(channel.schema));
      adv += ",\"schemaEncoding\":";
      json::append_string(adv, channel.schema_encoding);
      adv += "}";
    }
    adv += "]}";
    advertise = std::make_shared<const std::string>(std::move(adv));
  }

  void bind() {
    beast::error_code ec;
    const auto address = asio::ip::make_address(options.bind_address, ec);
    const std::string where = endpoint_text(options.bind_address, options.port);
    if (ec) throw std::runtime_error(where + ": not an IP address (" + ec.message() + ")");
    const tcp::endpoint endpoint(address, options.port);
    if (acceptor.open(endpoint.protocol(), ec)) {
      throw std::runtime_error(where + ": " + ec.message());
    }
    acceptor.set_option(asio::socket_base::reuse_address(true), ec);
    if (acceptor.bind(endpoint, ec)) throw std::runtime_error(where + ": " + ec.message());
    if (acceptor.listen(asio::socket_base::max_listen_connections, ec)) {
      throw std::runtime_error(where + ": " + ec.message());
    }
    port = acceptor.local_endpoint().port();
  }

  void start() {
    asio::post(strand, [self = shared_from_this()] { self->do_accept(); });
  }

  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);
  void deliver(ChannelId channel, std::uint64_t log_time_ns,
               const std::shared_ptr<const std::string>& payload);
  void shutdown_all();

  Strand strand;
  const ServerOptions options;
  std::map<ChannelId, ChannelSpec> channels;
  std::map<std::string, WebFile> files;
  std::shared_ptr<const std::string> server_info;
  std::shared_ptr<const std::string> advertise;
  tcp::acceptor acceptor;
  asio::steady_timer retry_timer;  // after an accept error such as EMFILE
  std::uint16_t port = 0;

  // Strand only.
  std::unordered_map<Connection*, std::weak_ptr<Connection>> connections;
  std::vector<WsSession*> ws_open;  // handshake done, not yet closed
  std::size_t http_connections = 0;
  std::size_t ws_slots = 0;  // upgrading or open: what max_clients bounds
  bool stopped = false;

  // Any thread.
  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> active_subscriptions{0};
  std::atomic<std::size_t> pending_publish_bytes{0};
  std::atomic<std::uint64_t> clients_connected{0};
  std::atomic<std::uint64_t> clients_total{0};
  std::atomic<std::uint64_t> clients_refused{0};
  std::atomic<std::uint64_t> messages_published{0};
  std::atomic<std::uint64_t> messages_sent{0};
  std::atomic<std::uint64_t> messages_dropped{0};
  std::atomic<std::uint64_t> protocol_errors{0};
  std::atomic<std::uint64_t> http_requests{0};
};

// One WebSocket client after its upgrade request was read.
class WsSession final : public Connection, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(std::shared_ptr<Core> core, tcp::socket socket)
      : core_(std::move(core)), ws_(std::move(socket)) {}
  ~WsSession() override { release(); }

  void start(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [name = core_->options.server_name](websocket::response_type& res) {
          res.set(http::field::server, name);
          res.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
        }));
    ws_.read_message_max(kMaxClientMessage);
    ws_.async_accept(request,
                     [self = shared_from_this()](beast::error_code ec) { self->on_handshake(ec); });
  }

  void shutdown() override {
    if (closed_) return;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
    release();
  }

  // A message of `channel` for every subscription of it (strand).
  void deliver(ChannelId channel, std::uint64_t log_time_ns,
               const std::shared_ptr<const std::string>& payload) {
    if (closed_) return;
    for (const Subscription& sub : subscriptions_) {
      if (sub.channel != channel) continue;
      Outgoing out;
      out.binary = true;
      out.header_size = kFrameHeaderBytes;
      out.header[0] = static_cast<char>(kOpMessageData);
      for (int k = 0; k < 4; ++k) out.header[1 + k] = static_cast<char>((sub.id >> (8 * k)) & 0xFF);
      for (int k = 0; k < 8; ++k) {
        out.header[5 + k] = static_cast<char>((log_time_ns >> (8 * k)) & 0xFF);
      }
      out.body = payload;
      if (queued_bytes_ + out.bytes() > core_->options.client_queue_bytes) {
        ++dropped_;
        core_->messages_dropped.fetch_add(1, std::memory_order_relaxed);
        warn_dropping();
        continue;
      }
      push(std::move(out));
    }
    write_next();
  }

 private:
  struct Subscription {
    std::uint32_t id;
    ChannelId channel;
  };
  struct Outgoing {
    bool binary = false;
    std::array<char, kFrameHeaderBytes> header{};
    std::size_t header_size = 0;
    std::shared_ptr<const std::string> body;
    // What the entry holds, its own size included: small messages count
    // their overhead too (the payload is shared, counted in every queue).
    std::size_t bytes() const { return sizeof(Outgoing) + header_size + body->size(); }
  };

  void on_handshake(beast::error_code ec) {
    if (ec || closed_) {
      shutdown();
      return;
    }
    open_ = true;
    core_->ws_open.push_back(this);
    core_->clients_connected.fetch_add(1);
    core_->clients_total.fetch_add(1);
    send_control(core_->server_info, true);
    send_control(core_->advertise, true);
    write_next();
    read_next();
  }

  void read_next() {
    ws_.async_read(read_buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      // Beast has already closed with code 1009 when the message was too big.
      if (ec == websocket::error::message_too_big) core_->protocol_errors.fetch_add(1);
      shutdown();
      return;
    }
    if (closed_) return;
    const auto data = read_buffer_.data();
    const std::string_view text(static_cast<const char*>(data.data()), data.size());
    if (ws_.got_text()) {
      handle_request(text);
    } else {
      error(
          "binary messages are not accepted: this server is read-only (no clientPublish, no "
          "services)");
    }
    read_buffer_.consume(read_buffer_.size());
    write_next();
    read_next();
  }

  void handle_request(std::string_view text) {
    const json::ParseResult parsed = json::parse(text);
    if (!parsed.value) {
      error("malformed JSON request: " + parsed.error);
      return;
    }
    const json::Value& request = *parsed.value;
    const json::Value* op = request.find("op");
    if (op == nullptr || !op->is_string()) {
      error("a request must be a JSON object with a string member \"op\"");
      return;
    }
    if (op->string == "subscribe") {
      subscribe(request);
    } else if (op->string == "unsubscribe") {
      unsubscribe(request);
    } else if (op->string == "advertise" || op->string == "unadvertise" ||
               op->string == "getParameters" || op->string == "setParameters" ||
               op->string == "subscribeParameterUpdates" ||
               op->string == "unsubscribeParameterUpdates" ||
               op->string == "subscribeConnectionGraph" ||
               op->string == "unsubscribeConnectionGraph" || op->string == "fetchAsset") {
      error("operation " + quote_op(op->string) +
            " is not supported: this server is read-only (capabilities: none)");
    } else {
      error("unknown operation " + quote_op(op->string));
    }
  }

  void subscribe(const json::Value& request) {
    const json::Value* list = request.find("subscriptions");
    if (list == nullptr || !list->is_array()) {
      error("subscribe: \"subscriptions\" must be an array");
      return;
    }
    std::size_t refused = 0;
    std::string first_reason;
    for (const json::Value& entry : list->array) {
      std::string reason = add_subscription(entry);
      if (reason.empty()) continue;
      if (refused++ == 0) first_reason = std::move(reason);
    }
    if (refused > 0) {
      error("subscribe: " + std::to_string(refused) + " of " + std::to_string(list->array.size()) +
            " subscriptions refused; first: " + first_reason);
    }
  }

  // Empty when `entry` became a subscription, else why not.
  std::string add_subscription(const json::Value& entry) {
    const json::Value* id_value = entry.find("id");
    const json::Value* channel_value = entry.find("channelId");
    const auto id_opt = id_value != nullptr ? id_value->as_uint(UINT32_MAX) : std::nullopt;
    const auto channel_opt =
        channel_value != nullptr ? channel_value->as_uint(UINT32_MAX) : std::nullopt;
    if (!id_opt.has_value() || !channel_opt.has_value()) {
      return "each subscription needs integer \"id\" and \"channelId\" in [0, 2^32)";
    }
    const auto id = static_cast<std::uint32_t>(id_opt.value_or(0));
    const auto channel = static_cast<ChannelId>(channel_opt.value_or(0));
    if (core_->channels.count(channel) == 0) return "no channel " + std::to_string(channel);
    for (const Subscription& sub : subscriptions_) {
      if (sub.id == id) return "subscription id " + std::to_string(id) + " is already in use";
      if (sub.channel == channel) {
        return "channel " + std::to_string(channel) + " is already subscribed (subscription " +
               std::to_string(sub.id) + ")";
      }
    }
    subscriptions_.push_back({id, channel});
    core_->active_subscriptions.fetch_add(1);
    return {};
  }

  void unsubscribe(const json::Value& request) {
    const json::Value* list = request.find("subscriptionIds");
    if (list == nullptr || !list->is_array()) {
      error("unsubscribe: \"subscriptionIds\" must be an array");
      return;
    }
    std::size_t unknown = 0;
    for (const json::Value& entry : list->array) {
      const auto id = entry.as_uint(UINT32_MAX);
      bool found = false;
      for (auto it = subscriptions_.begin(); id && it != subscriptions_.end(); ++it) {
        if (it->id == *id) {
          subscriptions_.erase(it);
          core_->active_subscriptions.fetch_sub(1);
          found = true;
          break;
        }
      }
      if (!found) ++unknown;
    }
    if (unknown > 0) {
      error("unsubscribe: " + std::to_string(unknown) + " of " +
            std::to_string(list->array.size()) + " subscription ids are not active");
    }
  }

  void error(const std::string& message) {
    core_->protocol_errors.fetch_add(1);
    send_control(std::make_shared<const std::string>(status_json(Level::kError, message)));
  }

  void warn_dropping() {
    const auto now = std::chrono::steady_clock::now();
    if (warned_ && now - last_warning_ < kDropWarningInterval) return;
    warned_ = true;
    last_warning_ = now;
    send_control(std::make_shared<const std::string>(status_json(
        Level::kWarning, "client too slow: " + std::to_string(dropped_) +
                             " messages dropped so far (queue limit " +
                             std::to_string(core_->options.client_queue_bytes) + " bytes)")));
  }

  // Text messages of the server: past a full data queue by kControlSlack at
  // most, the greetings (`always`) whatever their size.
  void send_control(std::shared_ptr<const std::string> text, bool always = false) {
    Outgoing out;
    out.body = std::move(text);
    if (!always &&
        queued_bytes_ + out.bytes() > core_->options.client_queue_bytes + kControlSlack) {
      return;
    }
    push(std::move(out));
  }

  void push(Outgoing&& out) {
    queued_bytes_ += out.bytes();
    queue_.push_back(std::move(out));
  }

  void write_next() {
    if (writing_ || closed_ || !open_ || queue_.empty()) return;
    writing_ = true;
    const Outgoing& out = queue_.front();
    ws_.binary(out.binary);
    const std::array<asio::const_buffer, 2> buffers{
        asio::buffer(out.header.data(), out.header_size), asio::buffer(*out.body)};
    ws_.async_write(buffers, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_write(ec);
    });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    const bool data = queue_.front().binary;
    queued_bytes_ -= queue_.front().bytes();
    queue_.pop_front();
    if (ec) {
      shutdown();
      return;
    }
    if (data) core_->messages_sent.fetch_add(1, std::memory_order_relaxed);
    write_next();
  }

  // Leaves the server's books (idempotent; also from the destructor, which
  // runs on the strand or while the io_context is destroyed).
  void release() {
    if (closed_) return;
    closed_ = true;
    if (open_) {
      for (auto it = core_->ws_open.begin(); it != core_->ws_open.end(); ++it) {
        if (*it == this) {
          core_->ws_open.erase(it);
          break;
        }
      }
      core_->clients_connected.fetch_sub(1);
    }
    core_->active_subscriptions.fetch_sub(subscriptions_.size());
    subscriptions_.clear();
    --core_->ws_slots;
    core_->connections.erase(this);
  }

  std::shared_ptr<Core> core_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer read_buffer_;
  std::deque<Outgoing> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool open_ = false;
  bool closed_ = false;
  std::vector<Subscription> subscriptions_;
  std::uint64_t dropped_ = 0;
  bool warned_ = false;
  std::chrono::steady_clock::time_point last_warning_;
};

// A TCP connection until it asks for a WebSocket upgrade: plain HTTP requests
// (keep-alive honoured) answered from the preloaded files.
class HttpSession final : public Connection, public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(std::shared_ptr<Core> core, tcp::socket socket)
      : core_(std::move(core)), stream_(std::move(socket)) {
    ++core_->http_connections;
  }
  ~HttpSession() override { release(); }

  void start() { read_next(); }

  void shutdown() override {
    if (done_) return;
    stream_.close();
    release();
  }

 private:
  void read_next() {
    parser_.emplace();
    parser_->header_limit(kMaxHttpHeader);
    parser_->body_limit(kMaxHttpBody);
    stream_.expires_after(kHttpTimeout);
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (done_) return;
    if (ec == http::error::end_of_stream || ec == asio::error::operation_aborted ||
        ec == beast::error::timeout || ec == asio::error::eof ||
        ec == asio::error::connection_reset) {
      shutdown();
      return;
    }
    if (ec) {  // not HTTP, or over the limits
      core_->http_requests.fetch_add(1);
      send_text(http::status::bad_request, 11, "bad request: " + ec.message() + "\n", true);
      return;
    }
    http::request<http::string_body> request = parser_->release();
    if (websocket::is_upgrade(request)) {
      upgrade(std::move(request));
      return;
    }
    core_->http_requests.fetch_add(1);
    answer(request);
  }

  void upgrade(http::request<http::string_body> request) {
    if (!offers_subprotocol(request)) {
      core_->clients_refused.fetch_add(1);
      send_text(http::status::bad_request, request.version(),
                "this endpoint speaks the Foxglove WebSocket protocol only: request the "
                "subprotocol foxglove.websocket.v1\n",
                true);
      return;
    }
    if (core_->ws_slots >= core_->options.max_clients || core_->stopped) {
      core_->clients_refused.fetch_add(1);
      send_text(http::status::service_unavailable, request.version(),
                "too many clients (at most " + std::to_string(core_->options.max_clients) + ")\n",
                true);
      return;
    }
    ++core_->ws_slots;
    auto session = std::make_shared<WsSession>(core_, stream_.release_socket());
    core_->connections.emplace(session.get(), session);
    release();
    session->start(std::move(request));
  }

  void answer(const http::request<http::string_body>& request) {
    const bool head = request.method() == http::verb::head;
    if (request.method() != http::verb::get && !head) {
      http::response<http::string_body> res{http::status::method_not_allowed, request.version()};
      res.set(http::field::allow, "GET, HEAD");
      res.set(http::field::content_type, "text/plain; charset=utf-8");
      res.body() = "method not allowed: this server answers GET and HEAD only\n";
      res.prepare_payload();
      send(std::move(res), !request.keep_alive());
      return;
    }
    std::string_view target(request.target().data(), request.target().size());
    target = target.substr(0, target.find_first_of("?#"));
    const bool root = target == "/";
    const auto it = core_->files.find(root ? std::string("/index.html") : std::string(target));
    if (it == core_->files.end()) {
      send_text(http::status::not_found, request.version(),
                root && core_->files.empty()
                    ? "ffteleop-view: the web page is not installed (no web root); the Foxglove "
                      "WebSocket endpoint is served on this port\n"
                    : "not found\n",
                !request.keep_alive(), head);
      return;
    }
    const WebFile& file = it->second;
    if (head) {
      http::response<http::empty_body> res{http::status::ok, request.version()};
      res.set(http::field::content_type, file.content_type);
      res.content_length(file.content.size());
      send(std::move(res), !request.keep_alive());
      return;
    }
    http::response<http::span_body<const char>> res{http::status::ok, request.version()};
    res.set(http::field::content_type, file.content_type);
    res.body() = {file.content.data(), file.content.size()};
    res.prepare_payload();
    send(std::move(res), !request.keep_alive());
  }

  void send_text(http::status status, unsigned version, std::string text, bool close,
                 bool head = false) {
    http::response<http::string_body> res{status, version};
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    if (head) {
      res.content_length(text.size());
    } else {
      res.body() = std::move(text);
      res.prepare_payload();
    }
    send(std::move(res), close);
  }

  template <class Body>
  void send(http::response<Body>&& res, bool close) {
    res.set(http::field::server, core_->options.server_name);
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.keep_alive(!close);
    auto response = std::make_shared<http::response<Body>>(std::move(res));
    stream_.expires_after(kHttpTimeout);
    http::async_write(
        stream_, *response,
        [self = shared_from_this(), response, close](beast::error_code ec, std::size_t) {
          if (self->done_) return;
          if (ec || close) {
            beast::error_code ignored;
            self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
            self->shutdown();
            return;
          }
          self->read_next();
        });
  }

  void release() {
    if (done_) return;
    done_ = true;
    --core_->http_connections;
    core_->connections.erase(this);
  }

  std::shared_ptr<Core> core_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool done_ = false;
};

void Core::do_accept() {
  if (stopped) return;
  acceptor.async_accept(strand,
                        [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
                          self->on_accept(ec, std::move(socket));
                        });
}

void Core::on_accept(beast::error_code ec, tcp::socket socket) {
  if (stopped) return;
  if (ec) {
    // EMFILE and the like: try again shortly instead of spinning.
    retry_timer.expires_after(std::chrono::milliseconds(100));
    retry_timer.async_wait([self = shared_from_this()](beast::error_code wait_ec) {
      if (!wait_ec) self->do_accept();
    });
    return;
  }
  if (http_connections >= kMaxHttpConnections) {
    clients_refused.fetch_add(1);
    beast::error_code ignored;
    socket.close(ignored);
  } else {
    // Small frames at 1 kHz: no Nagle delay behind the peer's delayed ACKs.
    beast::error_code ignored;
    socket.set_option(tcp::no_delay(true), ignored);
    auto session = std::make_shared<HttpSession>(shared_from_this(), std::move(socket));
    connections.emplace(session.get(), session);
    session->start();
  }
  do_accept();
}

void Core::deliver(ChannelId channel, std::uint64_t log_time_ns,
                   const std::shared_ptr<const std::string>& payload) {
  if (stopped) return;
  for (WsSession* session : ws_open) session->deliver(channel, log_time_ns, payload);
}

void Core::shutdown_all() {
  if (stopped) return;
  stopped = true;
  beast::error_code ignored;
  acceptor.close(ignored);
  retry_timer.cancel();
  std::vector<std::shared_ptr<Connection>> open;
  open.reserve(connections.size());
  for (auto& [raw, weak] : connections) {
    if (auto strong = weak.lock()) open.push_back(std::move(strong));
  }
  for (auto& connection : open) connection->shutdown();
}

}  // namespace

struct FoxgloveServer::Impl {
  std::shared_ptr<Core> core;
};

FoxgloveServer::FoxgloveServer(boost::asio::io_context& io, const ServerOptions& options,
                               std::vector<ChannelSpec> channels)
    : impl_(std::make_shared<Impl>()) {
  impl_->core = std::make_shared<Core>(io, options, std::move(channels));
  impl_->core->start();
}

FoxgloveServer::~FoxgloveServer() { stop(); }

std::uint16_t FoxgloveServer::port() const { return impl_->core->port; }

void FoxgloveServer::publish(ChannelId channel, std::uint64_t log_time_ns,
                             std::string_view payload) {
  Core& core = *impl_->core;
  core.messages_published.fetch_add(1, std::memory_order_relaxed);
  if (core.stopping.load() || core.active_subscriptions.load() == 0) return;
  if (core.channels.count(channel) == 0) return;
  // Bounded even when the server's thread falls behind the publishers.
  const std::size_t bytes = payload.size() + sizeof(std::string);
  if (core.pending_publish_bytes.fetch_add(bytes) + bytes > kMaxPendingPublishBytes) {
    core.pending_publish_bytes.fetch_sub(bytes);
    core.messages_dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  auto data = std::make_shared<const std::string>(payload);
  asio::post(core.strand,
             [core = impl_->core, channel, log_time_ns, data = std::move(data), bytes] {
               core->pending_publish_bytes.fetch_sub(bytes);
               core->deliver(channel, log_time_ns, data);
             });
}

ServerStats FoxgloveServer::stats() const {
  const Core& core = *impl_->core;
  ServerStats s;
  s.clients_connected = core.clients_connected.load();
  s.clients_total = core.clients_total.load();
  s.clients_refused = core.clients_refused.load();
  s.messages_published = core.messages_published.load();
  s.messages_sent = core.messages_sent.load();
  s.messages_dropped = core.messages_dropped.load();
  s.protocol_errors = core.protocol_errors.load();
  s.http_requests = core.http_requests.load();
  return s;
}

void FoxgloveServer::stop() {
  Core& core = *impl_->core;
  if (core.stopping.exchange(true)) return;
  asio::post(core.strand, [core = impl_->core] { core->shutdown_all(); });
}

}  // namespace ffteleop::view
