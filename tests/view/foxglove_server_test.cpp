// FoxgloveServer against Beast WebSocket/HTTP clients in this process, on
// loopback and an ephemeral port, fed by a publisher thread at 1 kHz
// (docs/view.md, "Server" and "Tests"). Every wait is bounded in time and
// every loop in count.
#include "view/server/foxglove_server.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "view/server/json.hpp"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = asio::ip::tcp;
using ffteleop::view::ChannelId;
using ffteleop::view::ChannelSpec;
using ffteleop::view::FoxgloveServer;
using ffteleop::view::ServerOptions;
using ffteleop::view::ServerStats;
using namespace std::chrono_literals;
namespace json = ffteleop::view::json;

constexpr std::uint64_t kStampBase = 1'700'000'000'000'000'000ull;  // log time of message 0

// Bytes 0-255 and a few more: the schema must survive base64 exactly.
std::string binary_schema(int salt) {
  std::string s;
  for (int i = 0; i < 300; ++i) s.push_back(static_cast<char>((i * 7 + salt) & 0xFF));
  return s;
}

std::vector<ChannelSpec> test_channels() {
  return {
      {1, "/slave/state", "protobuf", "ffteleop.record.SlaveState", "protobuf", binary_schema(1)},
      {2, "/master/command", "protobuf", "ffteleop.record.ForceCommand", "protobuf",
       binary_schema(2)},
      {3, "/q\"uote\\d\n", "protobuf", "x.Y", "protobuf", ""},  // escaping in advertise
  };
}

// Payload of message `seq`: its number (8 bytes LE) then a pattern of it.
std::string payload_for(std::uint64_t seq, std::size_t size) {
  std::string p(std::max<std::size_t>(size, 8), '\0');
  for (int k = 0; k < 8; ++k) p[k] = static_cast<char>((seq >> (8 * k)) & 0xFF);
  for (std::size_t k = 8; k < p.size(); ++k) p[k] = static_cast<char>((seq + k) & 0xFF);
  return p;
}

std::uint64_t read_le(std::string_view s, std::size_t offset, int bytes) {
  std::uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(s[offset + k]);
  return v;
}

std::string base64_decode(std::string_view in) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : in) {
    if (c == '=') break;
    const int v = value(c);
    if (v < 0) return "<invalid base64>";
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

// AddressSanitizer keeps freed memory in quarantine (256 MiB): the resident
// size then says nothing about the server's queues, only the counts do.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kRssMeaningful = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kRssMeaningful = false;
#else
constexpr bool kRssMeaningful = true;
#endif
#else
constexpr bool kRssMeaningful = true;
#endif

std::size_t rss_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

// Runs `io` until `done()` or the timeout; false on timeout.
bool run_until(asio::io_context& io, const std::function<bool()>& done,
               std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  io.restart();
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    if (io.run_one_until(deadline) == 0) {
      io.restart();
      std::this_thread::sleep_for(1ms);
    }
  }
  return true;
}

// The server on its own io_context thread.
class ServerRunner {
 public:
  explicit ServerRunner(ServerOptions options = {},
                        std::vector<ChannelSpec> channels = test_channels()) {
    options.port = 0;
    server_ = std::make_unique<FoxgloveServer>(io_, options, std::move(channels));
    thread_ = std::thread([this] {
      io_.run();
      finished_.set_value();
    });
  }
  ~ServerRunner() { stop(); }
  // stop() must let io_context::run() return: checked, bounded.
  bool stop() {
    if (!thread_.joinable()) return true;
    server_->stop();
    const bool returned = finished_future_.wait_for(10s) == std::future_status::ready;
    if (!returned) {
      ADD_FAILURE() << "io_context::run() did not return within 10 s of stop()";
      io_.stop();
    }
    thread_.join();
    return returned;
  }
  FoxgloveServer& server() { return *server_; }
  std::uint16_t port() const { return server_->port(); }
  ServerStats stats() const { return server_->stats(); }

 private:
  asio::io_context io_;
  std::unique_ptr<FoxgloveServer> server_;
  std::promise<void> finished_;
  std::future<void> finished_future_ = finished_.get_future();
  std::thread thread_;
};

// Publishes message 0, 1, 2, ... of `channel` at 1 kHz until destroyed.
class Publisher {
 public:
  Publisher(FoxgloveServer& server, ChannelId channel, std::size_t payload_bytes,
            std::uint64_t max_messages = 60'000)
      : thread_([this, &server, channel, payload_bytes, max_messages] {
          auto next = std::chrono::steady_clock::now();
          for (std::uint64_t seq = 0; seq < max_messages && !stop_.load(); ++seq) {
            server.publish(channel, kStampBase + seq, payload_for(seq, payload_bytes));
            count_.store(seq + 1);
            next += 1ms;
            std::this_thread::sleep_until(next);
          }
        }) {}
  ~Publisher() { stop(); }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t count() const { return count_.load(); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> count_{0};
  std::thread thread_;
};

struct Frame {
  bool binary = false;
  std::string data;
};

// Message Data checked against payload_for(): what one subscription saw.
struct Tally {
  std::uint64_t frames = 0;
  std::uint64_t first_seq = 0;
  std::uint64_t last_seq = 0;
  std::uint64_t gaps = 0;       // a sequence number skipped
  std::uint64_t disorder = 0;   // one that went backwards or repeated
  std::uint64_t malformed = 0;  // wrong opcode, stamp or payload
  std::uint64_t texts = 0;      // JSON messages meanwhile
  std::uint64_t warnings = 0;   // of them status level 1
};

class WsClient {
 public:
  explicit WsClient(asio::io_context& io) : io_(io), ws_(io) {}

  // TCP connect only (for clients that leave mid-handshake).
  bool connect_tcp(std::uint16_t port, int receive_buffer = 0) {
    auto& socket = ws_.next_layer();
    beast::error_code ec;
    socket.open(tcp::v4(), ec);
    if (receive_buffer > 0) {
      socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer), ec);
    }
    bool done = false;
    socket.async_connect({asio::ip::make_address("127.0.0.1"), port}, [&](beast::error_code e) {
      ec = e;
      done = true;
    });
    return run_until(
               io_, [&] { return done; }, 5s) &&
           !ec;
  }

  // Upgrade with the given subprotocol offer (empty: none); true when accepted.
  bool handshake(std::uint16_t port, const std::string& subprotocols = "foxglove.websocket.v1") {
    ws_.set_option(websocket::stream_base::decorator([subprotocols](websocket::request_type& req) {
      if (!subprotocols.empty()) req.set(http::field::sec_websocket_protocol, subprotocols);
    }));
    ws_.read_message_max(64u << 20);
    bool done = false;
    ws_.async_handshake(response_, "127.0.0.1:" + std::to_string(port), "/",
                        [&](beast::error_code e) {
                          error_ = e;
                          done = true;
                        });
    return run_until(
               io_, [&] { return done; }, 5s) &&
           !error_;
  }

  bool connect(std::uint16_t port, int receive_buffer = 0) {
    return connect_tcp(port, receive_buffer) && handshake(port);
  }

  // The next message, or nothing on timeout or error (error() tells).
  std::optional<Frame> read(std::chrono::milliseconds timeout = 3s) {
    bool done = false;
    buffer_.clear();
    ws_.async_read(buffer_, [&](beast::error_code e, std::size_t) {
      error_ = e;
      done = true;
    });
    if (!run_until(
            io_, [&] { return done; }, timeout)) {
      // Give up on this client: close its socket and let the read finish.
      beast::error_code ignored;
      ws_.next_layer().close(ignored);
      run_until(
          io_, [&] { return done; }, 2s);
      timed_out_ = true;
      return std::nullopt;
    }
    if (error_) return std::nullopt;
    return Frame{ws_.got_binary(), beast::buffers_to_string(buffer_.data())};
  }

  // The next JSON message, skipping binary frames (at most `max_skip`).
  std::optional<json::Value> read_json(std::chrono::milliseconds timeout = 3s,
                                       int max_skip = 100'000) {
    for (int i = 0; i <= max_skip; ++i) {
      auto frame = read(timeout);
      if (!frame) return std::nullopt;
      if (frame->binary) continue;
      auto parsed = json::parse(frame->data);
      if (!parsed.value) {
        ADD_FAILURE() << "server sent invalid JSON: " << parsed.error << ": " << frame->data;
        return std::nullopt;
      }
      return std::move(*parsed.value);
    }
    return std::nullopt;
  }

  bool write(const std::string& data, bool binary = false) {
    bool done = false;
    ws_.binary(binary);
    ws_.async_write(asio::buffer(data), [&](beast::error_code e, std::size_t) {
      error_ = e;
      done = true;
    });
    return run_until(
               io_, [&] { return done; }, 5s) &&
           !error_;
  }

  bool subscribe(std::uint32_t id, ChannelId channel) {
    return write("{\"op\":\"subscribe\",\"subscriptions\":[{\"id\":" + std::to_string(id) +
                 ",\"channelId\":" + std::to_string(channel) + "}]}");
  }

  // serverInfo then advertise, as every client gets them first.
  bool read_greeting() {
    auto info = read_json();
    auto adv = read_json();
    return info && adv && info->find("op") && info->find("op")->string == "serverInfo" &&
           adv->find("op") && adv->find("op")->string == "advertise";
  }

  // Reads without end on io_ (another thread may run it), checking frames of
  // subscription `sub_id` into tally() until the connection ends.
  void start_tallying(std::uint32_t sub_id) {
    buffer_.clear();
    ws_.async_read(buffer_, [this, sub_id](beast::error_code e, std::size_t) {
      if (e) {
        ended_.store(true);
        return;
      }
      {
        std::lock_guard lock(mutex_);
        tally_frame(sub_id);
      }
      start_tallying(sub_id);
    });
  }

  Tally tally() const {
    std::lock_guard lock(mutex_);
    return tally_;
  }
  bool ended() const { return ended_.load(); }

  void close_tcp() {
    beast::error_code ignored;
    ws_.next_layer().shutdown(tcp::socket::shutdown_both, ignored);
    ws_.next_layer().close(ignored);
  }
  bool close_ws() {
    bool done = false;
    ws_.async_close(websocket::close_code::normal, [&](beast::error_code e) {
      error_ = e;
      done = true;
    });
    return run_until(
               io_, [&] { return done; }, 5s) &&
           !error_;
  }
  // Sends raw bytes on the TCP socket (a partial upgrade request).
  void write_raw(const std::string& bytes) {
    beast::error_code ignored;
    asio::write(ws_.next_layer(), asio::buffer(bytes), ignored);
  }

  const websocket::response_type& response() const { return response_; }
  beast::error_code error() const { return error_; }
  bool timed_out() const { return timed_out_; }

 private:
  void tally_frame(std::uint32_t sub_id) {
    const std::string data = beast::buffers_to_string(buffer_.data());
    if (!ws_.got_binary()) {
      ++tally_.texts;
      auto parsed = json::parse(data);
      if (parsed.value && parsed.value->find("level") && parsed.value->find("level")->number == 1) {
        ++tally_.warnings;
      }
      return;
    }
    if (data.size() < 13 + 8 || data[0] != 1 || read_le(data, 1, 4) != sub_id) {
      ++tally_.malformed;
      return;
    }
    const std::uint64_t stamp = read_le(data, 5, 8);
    const std::string_view payload = std::string_view(data).substr(13);
    const std::uint64_t seq = read_le(payload, 0, 8);
    if (stamp != kStampBase + seq || payload != payload_for(seq, payload.size())) {
      ++tally_.malformed;
      return;
    }
    if (tally_.frames == 0) {
      tally_.first_seq = seq;
    } else if (seq <= tally_.last_seq) {
      ++tally_.disorder;
    } else if (seq != tally_.last_seq + 1) {
      tally_.gaps += seq - tally_.last_seq - 1;
    }
    tally_.last_seq = seq;
    ++tally_.frames;
  }

  asio::io_context& io_;
  websocket::stream<tcp::socket> ws_;
  beast::flat_buffer buffer_;
  websocket::response_type response_;
  beast::error_code error_;
  bool timed_out_ = false;
  mutable std::mutex mutex_;
  Tally tally_;
  std::atomic<bool> ended_{false};
};

struct HttpReply {
  unsigned status = 0;
  std::string body;
  std::string content_type;
  std::string cache_control;
  std::string allow;
  std::string content_length;
};

std::optional<HttpReply> http_request(std::uint16_t port, http::verb method,
                                      const std::string& target) {
  asio::io_context io;
  tcp::socket socket(io);
  beast::error_code ec;
  bool done = false;
  socket.async_connect({asio::ip::make_address("127.0.0.1"), port}, [&](beast::error_code e) {
    ec = e;
    done = true;
  });
  if (!run_until(
          io, [&] { return done; }, 5s) ||
      ec)
    return std::nullopt;
  http::request<http::string_body> req{method, target, 11};
  req.set(http::field::host, "127.0.0.1");
  if (method == http::verb::post) req.body() = "x=1";
  req.prepare_payload();
  done = false;
  http::async_write(socket, req, [&](beast::error_code e, std::size_t) {
    ec = e;
    done = true;
  });
  if (!run_until(
          io, [&] { return done; }, 5s) ||
      ec)
    return std::nullopt;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  if (method == http::verb::head) parser.skip(true);
  done = false;
  http::async_read(socket, buffer, parser, [&](beast::error_code e, std::size_t) {
    ec = e;
    done = true;
  });
  if (!run_until(
          io, [&] { return done; }, 5s) ||
      ec)
    return std::nullopt;
  const auto& res = parser.get();
  HttpReply reply;
  reply.status = res.result_int();
  reply.body = res.body();
  reply.content_type = std::string(res[http::field::content_type]);
  reply.cache_control = std::string(res[http::field::cache_control]);
  reply.allow = std::string(res[http::field::allow]);
  reply.content_length = std::string(res[http::field::content_length]);
  return reply;
}

// Polls `condition` every 10 ms for at most `timeout`.
bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

// Reads frames until one binary frame of message data arrives (bounded).
std::optional<Frame> read_data(WsClient& client, int max_frames = 1000) {
  for (int i = 0; i < max_frames; ++i) {
    auto frame = client.read();
    if (!frame) return std::nullopt;
    if (frame->binary) return frame;
  }
  return std::nullopt;
}

std::string op_of(const json::Value& v) {
  const json::Value* op = v.find("op");
  return op && op->is_string() ? op->string : "";
}

// ------------------------------------------------------------------ JSON

TEST(FoxgloveJson, ParsesStrictJson) {
  auto r = json::parse(
      R"( {"op":"subscribe","subscriptions":[{"id":0,"channelId":3}],"x":[true,false,null,-1.5e2,"\u00e9\ud83d\ude00\n"]} )");
  ASSERT_TRUE(r.value) << r.error;
  EXPECT_EQ(r.value->find("op")->string, "subscribe");
  const json::Value& subs = *r.value->find("subscriptions");
  ASSERT_TRUE(subs.is_array());
  EXPECT_EQ(subs.array.at(0).find("channelId")->as_uint(UINT32_MAX), 3u);
  const json::Value& x = *r.value->find("x");
  EXPECT_TRUE(x.array.at(0).boolean);
  EXPECT_EQ(x.array.at(2).type, json::Value::Type::kNull);
  EXPECT_DOUBLE_EQ(x.array.at(3).number, -150.0);
  EXPECT_EQ(x.array.at(4).string, "\xc3\xa9\xf0\x9f\x98\x80\n");
  EXPECT_FALSE(x.array.at(3).as_uint(UINT32_MAX));  // negative
}

TEST(FoxgloveJson, RefusesWhatIsNotJson) {
  const std::vector<std::string> bad = {
      "",
      "{",
      "{\"a\":1,}",
      "[1,]",
      "{\"a\":1,\"a\":2}",  // duplicate key
      "{a:1}",
      "'x'",
      "01",
      "1.",
      ".5",
      "-",
      "1e",
      "NaN",
      "Infinity",
      "1e999",
      "\"\\x\"",
      "\"\\ud800\"",
      "\"\\udc00\"",
      "\"\x01\"",
      "\"\xff\"",
      "\"\xc0\xaf\"",      // overlong '/'
      "\"\xed\xa0\x80\"",  // an encoded surrogate
      "{} {}",
      "/* c */ {}",
      "tru",
      "[1 2]",
  };
  for (const auto& text : bad) {
    auto r = json::parse(text);
    EXPECT_FALSE(r.value) << "accepted: " << text;
    EXPECT_FALSE(r.error.empty());
  }
}

TEST(FoxgloveJson, LimitsDepthSizeAndCount) {
  json::Limits limits;
  limits.max_depth = 16;
  EXPECT_TRUE(json::parse(std::string(16, '[') + std::string(16, ']'), limits).value);
  EXPECT_FALSE(json::parse(std::string(17, '[') + std::string(17, ']'), limits).value);
  // A deep document does not recurse past the limit (no stack overflow).
  auto deep = json::parse(std::string(1'000'000, '['), {.max_bytes = 2'000'000});
  EXPECT_FALSE(deep.value);
  EXPECT_NE(deep.error.find("nested deeper"), std::string::npos) << deep.error;
  EXPECT_FALSE(json::parse("\"" + std::string(70'000, 'a') + "\"").value);  // > 64 KiB
  std::string many = "[";
  for (int i = 0; i < 9000; ++i) many += i ? ",0" : "0";
  many += "]";
  EXPECT_FALSE(json::parse(many).value);
}

TEST(FoxgloveJson, WritesEscapedStringsAndBase64) {
  std::string out;
  json::append_string(out, std::string("a\"b\\c\n\x01\x7f\xc3\xa9\xff", 11));
  EXPECT_EQ(out, "\"a\\\"b\\\\c\\n\\u0001\x7f\xc3\xa9\xef\xbf\xbd\"");
  auto back = json::parse(out);
  ASSERT_TRUE(back.value) << back.error;
  EXPECT_EQ(back.value->string, std::string("a\"b\\c\n\x01\x7f\xc3\xa9\xef\xbf\xbd"));
  // RFC 4648 test vectors.
  EXPECT_EQ(json::base64_encode(""), "");
  EXPECT_EQ(json::base64_encode("f"), "Zg==");
  EXPECT_EQ(json::base64_encode("fo"), "Zm8=");
  EXPECT_EQ(json::base64_encode("foo"), "Zm9v");
  EXPECT_EQ(json::base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(json::base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(json::base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_decode(json::base64_encode(binary_schema(5))), binary_schema(5));
}

// ------------------------------------------------------------- handshake

TEST(FoxgloveServer, HandshakeSendsServerInfoThenAdvertise) {
  ServerRunner runner;
  asio::io_context io;
  WsClient client(io);
  ASSERT_TRUE(client.connect(runner.port())) << client.error().message();
  EXPECT_EQ(client.response()[http::field::sec_websocket_protocol], "foxglove.websocket.v1");

  auto info = client.read_json();
  ASSERT_TRUE(info);
  EXPECT_EQ(op_of(*info), "serverInfo");
  EXPECT_EQ(info->find("name")->string, "ffteleop-view");
  ASSERT_TRUE(info->find("capabilities") && info->find("capabilities")->is_array());
  EXPECT_TRUE(info->find("capabilities")->array.empty());  // read-only
  EXPECT_EQ(info->find("supportedEncodings"), nullptr);
  ASSERT_TRUE(info->find("sessionId") && info->find("sessionId")->is_string());
  ASSERT_TRUE(info->find("metadata") && info->find("metadata")->find("ffteleop_version"));

  auto adv = client.read_json();
  ASSERT_TRUE(adv);
  EXPECT_EQ(op_of(*adv), "advertise");
  const auto& channels = adv->find("channels")->array;
  const auto expected = test_channels();
  ASSERT_EQ(channels.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const json::Value& c = channels[i];
    EXPECT_EQ(c.find("id")->as_uint(UINT32_MAX), expected[i].id);
    EXPECT_EQ(c.find("topic")->string, expected[i].topic);
    EXPECT_EQ(c.find("encoding")->string, "protobuf");
    EXPECT_EQ(c.find("schemaName")->string, expected[i].schema_name);
    EXPECT_EQ(c.find("schemaEncoding")->string, "protobuf");
    EXPECT_EQ(base64_decode(c.find("schema")->string), expected[i].schema);
  }
  EXPECT_TRUE(eventually([&] { return runner.stats().clients_connected == 1; }, 2s));
  EXPECT_EQ(runner.stats().clients_total, 1u);
}

TEST(FoxgloveServer, UpgradeWithoutTheSubprotocolIsRefusedWith400) {
  ServerRunner runner;
  for (const std::string offer : {"", "json", "foxglove.websocket.v2, foxglove.websocket"}) {
    asio::io_context io;
    WsClient client(io);
    ASSERT_TRUE(client.connect_tcp(runner.port()));
    EXPECT_FALSE(client.handshake(runner.port(), offer)) << "offer: " << offer;
    EXPECT_EQ(client.response().result_int(), 400u) << "offer: " << offer;
  }
  // Offered among others, it is chosen.
  asio::io_context io;
  WsClient client(io);
  ASSERT_TRUE(client.connect_tcp(runner.port()));
  ASSERT_TRUE(client.handshake(runner.port(), "json, foxglove.websocket.v1"));
  EXPECT_EQ(client.response()[http::field::sec_websocket_protocol], "foxglove.websocket.v1");
  EXPECT_EQ(runner.stats().clients_refused, 3u);
}

// ------------------------------------------------------------- streaming

TEST(FoxgloveServer, SubscribeStreamsMessagesInOrderAndUnsubscribeStops) {
  ServerRunner runner;
  Publisher publisher(runner.server(), 1, 100);
  asio::io_context io;
  WsClient client(io);
  ASSERT_TRUE(client.connect(runner.port()));
  ASSERT_TRUE(client.read_greeting());
  ASSERT_TRUE(client.subscribe(7, 1));
  std::uint64_t expected_seq = 0;
  for (int i = 0; i < 200; ++i) {
    auto frame = client.read();
    ASSERT_TRUE(frame) << client.error().message();
    ASSERT_TRUE(frame->binary);
    ASSERT_GE(frame->data.size(), 13u + 100u);
    EXPECT_EQ(frame->data[0], 1);               // Message Data
    EXPECT_EQ(read_le(frame->data, 1, 4), 7u);  // the subscription id
    const std::string payload = frame->data.substr(13);
    const std::uint64_t seq = read_le(payload, 0, 8);
    EXPECT_EQ(read_le(frame->data, 5, 8), kStampBase + seq);
    EXPECT_EQ(payload, payload_for(seq, 100));
    if (i > 0) {
      ASSERT_EQ(seq, expected_seq) << "messages out of order or missing";
    }
    expected_seq = seq + 1;
  }
  ASSERT_TRUE(client.write(R"({"op":"unsubscribe","subscriptionIds":[7]})"));
  // What was queued still arrives, then nothing while the publisher goes on.
  int after = 0;
  while (after < 2000 && client.read(400ms)) ++after;
  EXPECT_TRUE(client.timed_out()) << "still receiving after unsubscribe";
  EXPECT_LT(after, 2000);
  EXPECT_EQ(runner.stats().protocol_errors, 0u);
  EXPECT_GE(runner.stats().messages_sent, 200u);
}

TEST(FoxgloveServer, TwoSubscriptionsOfOneChannelAndOneClientOfTwo) {
  ServerRunner runner;
  Publisher publisher1(runner.server(), 1, 32);
  Publisher publisher2(runner.server(), 2, 16);
  asio::io_context io;
  WsClient a(io), b(io);
  ASSERT_TRUE(a.connect(runner.port()) && a.read_greeting());
  ASSERT_TRUE(b.connect(runner.port()) && b.read_greeting());
  ASSERT_TRUE(a.write(
      R"({"op":"subscribe","subscriptions":[{"id":10,"channelId":1},{"id":20,"channelId":2}]})"));
  ASSERT_TRUE(b.subscribe(10, 1));  // the same id on another client is its own

  int a10 = 0, a20 = 0;
  for (int i = 0; i < 400 && (a10 < 50 || a20 < 50); ++i) {
    auto frame = read_data(a);
    ASSERT_TRUE(frame);
    const auto sub = read_le(frame->data, 1, 4);
    const std::size_t size = frame->data.size() - 13;
    if (sub == 10) {
      ++a10;
      EXPECT_EQ(size, 32u);
    } else if (sub == 20) {
      ++a20;
      EXPECT_EQ(size, 16u);
    } else {
      ADD_FAILURE() << "unknown subscription id " << sub;
    }
  }
  EXPECT_GE(a10, 50);
  EXPECT_GE(a20, 50);
  for (int i = 0; i < 50; ++i) {
    auto frame = read_data(b);
    ASSERT_TRUE(frame);
    EXPECT_EQ(read_le(frame->data, 1, 4), 10u);
    EXPECT_EQ(frame->data.size() - 13, 32u);
  }
  // One subscription per channel and per id on a client (the protocol's rule).
  const auto errors = runner.stats().protocol_errors;
  ASSERT_TRUE(b.subscribe(11, 1));  // channel 1 again
  auto status = b.read_json();
  ASSERT_TRUE(status);
  EXPECT_EQ(op_of(*status), "status");
  EXPECT_EQ(status->find("level")->number, 2);
  EXPECT_NE(status->find("message")->string.find("already subscribed"), std::string::npos);
  ASSERT_TRUE(b.subscribe(10, 2));  // id 10 again
  status = b.read_json();
  ASSERT_TRUE(status);
  EXPECT_NE(status->find("message")->string.find("already in use"), std::string::npos);
  EXPECT_EQ(runner.stats().protocol_errors, errors + 2);
}

// ------------------------------------------------------------ bad clients

TEST(FoxgloveServer, BadRequestsGetErrorStatusAndTheServerStaysUp) {
  ServerRunner runner;
  Publisher publisher(runner.server(), 1, 20);
  asio::io_context io;
  WsClient client(io);
  ASSERT_TRUE(client.connect(runner.port()) && client.read_greeting());
  const std::vector<std::string> bad = {
      R"({"op":"advertise","channels":[{"id":1,"topic":"x","encoding":"json","schemaName":"y"}]})",
      R"({"op":"unadvertise","channelIds":[1]})",
      R"({"op":"getParameters","parameterNames":[]})",
      R"({"op":"setParameters","parameters":[{"name":"a","value":1}]})",
      R"({"op":"subscribeParameterUpdates","parameterNames":[]})",
      R"({"op":"unsubscribeParameterUpdates","parameterNames":[]})",
      R"({"op":"subscribeConnectionGraph"})",
      R"({"op":"fetchAsset","uri":"file:///etc/passwd","requestId":1})",
      R"({"op":"callService"})",
      R"({"op":"no such op"})",
      R"({"op":)",
      R"(not json)",
      R"([1,2,3])",
      R"({"noop":1})",
      R"({"op":5})",
      std::string(5000, '[') + std::string(5000, ']'),
      R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})",
      R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
      R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
      R"({"op":"subscribe","subscriptions":[{"id":"1","channelId":1}]})",
      R"({"op":"subscribe","subscriptions":{}})",
      R"({"op":"unsubscribe","subscriptionIds":[42]})",
      R"({"op":"unsubscribe"})",
  };
  for (const auto& request : bad) {
    const auto before = runner.stats().protocol_errors;
    ASSERT_TRUE(client.write(request)) << request;
    auto status = client.read_json();
    ASSERT_TRUE(status) << "no answer to " << request.substr(0, 80);
    EXPECT_EQ(op_of(*status), "status") << request.substr(0, 80);
    ASSERT_TRUE(status->find("level"));
    EXPECT_EQ(status->find("level")->number, 2) << request.substr(0, 80);
    EXPECT_FALSE(status->find("message")->string.empty());
    EXPECT_TRUE(eventually([&] { return runner.stats().protocol_errors == before + 1; }, 2s))
        << request.substr(0, 80);
  }
  // Binary frames from a client (Client Message Data, Service Call Request).
  for (const std::string& frame : {std::string("\x01\x01\x00\x00\x00hello", 10),
                                   std::string("\x02\x01\x00\x00\x00", 5), std::string()}) {
    ASSERT_TRUE(client.write(frame, true));
    auto status = client.read_json();
    ASSERT_TRUE(status);
    EXPECT_EQ(status->find("level")->number, 2);
    EXPECT_NE(status->find("message")->string.find("read-only"), std::string::npos);
  }
  EXPECT_EQ(runner.stats().protocol_errors, bad.size() + 3);
  // The same client still gets data.
  ASSERT_TRUE(client.subscribe(1, 1));
  ASSERT_TRUE(read_data(client));

  // An oversize message (> 64 KiB) closes that client only (close code 1009,
  // or a reset when the client was still writing).
  const auto errors = runner.stats().protocol_errors;
  WsClient big(io);
  ASSERT_TRUE(big.connect(runner.port()) && big.read_greeting());
  big.write("{\"op\":\"subscribe\",\"pad\":\"" + std::string(100'000, 'x') + "\"}");
  bool closed = false;
  for (int i = 0; i < 100 && !closed; ++i) closed = !big.read(3s);
  EXPECT_TRUE(closed);
  EXPECT_FALSE(big.timed_out());
  EXPECT_TRUE(eventually([&] { return runner.stats().clients_connected == 1; }, 2s));
  EXPECT_EQ(runner.stats().protocol_errors, errors + 1);
  // Both the first client and a new one are served.
  ASSERT_TRUE(read_data(client));
  WsClient next(io);
  ASSERT_TRUE(next.connect(runner.port()) && next.read_greeting());
  ASSERT_TRUE(next.subscribe(3, 1));
  ASSERT_TRUE(read_data(next));
}

TEST(FoxgloveServer, MaxClientsRefusesWith503) {
  ServerOptions options;
  options.max_clients = 2;
  ServerRunner runner(options);
  asio::io_context io;
  auto a = std::make_unique<WsClient>(io);
  WsClient b(io), c(io);
  ASSERT_TRUE(a->connect(runner.port()));
  ASSERT_TRUE(b.connect(runner.port()));
  ASSERT_TRUE(c.connect_tcp(runner.port()));
  EXPECT_FALSE(c.handshake(runner.port()));
  EXPECT_EQ(c.response().result_int(), 503u);
  EXPECT_EQ(runner.stats().clients_refused, 1u);
  ASSERT_TRUE(a->close_ws());
  a.reset();
  ASSERT_TRUE(eventually([&] { return runner.stats().clients_connected == 1; }, 3s));
  WsClient d(io);
  EXPECT_TRUE(d.connect(runner.port()));
}

// ------------------------------------------------------------------ HTTP

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("foxglove_server_test_" + std::to_string(getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  void write(const std::string& name, const std::string& content) {
    fs::create_directories((path_ / name).parent_path());
    std::ofstream(path_ / name, std::ios::binary) << content;
  }
  std::string path() const { return path_.string(); }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

TEST(FoxgloveServer, HttpServesOnlyThePreloadedFiles) {
  TempDir web;
  const std::string index = "<!doctype html><title>ffteleop-view</title>\n";
  web.write("index.html", index);
  web.write("app.js", "console.log(1);\n");
  web.write("css/style.css", "body{}\n");
  web.write("logo.png", std::string("\x89PNG\r\n\x1a\n\0\0", 10));
  web.write(".hidden", "secret");
  ServerOptions options;
  options.web_root = web.path();
  ServerRunner runner(options);
  web.write("late.js", "written after construction\n");  // never served

  auto root = http_request(runner.port(), http::verb::get, "/");
  ASSERT_TRUE(root);
  EXPECT_EQ(root->status, 200u);
  EXPECT_EQ(root->body, index);
  EXPECT_EQ(root->content_type, "text/html; charset=utf-8");
  EXPECT_EQ(root->cache_control, "no-store");
  auto js = http_request(runner.port(), http::verb::get, "/app.js?v=1");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200u);
  EXPECT_EQ(js->content_type, "text/javascript; charset=utf-8");
  auto css = http_request(runner.port(), http::verb::get, "/css/style.css");
  ASSERT_TRUE(css);
  EXPECT_EQ(css->status, 200u);
  EXPECT_EQ(css->content_type, "text/css; charset=utf-8");
  auto png = http_request(runner.port(), http::verb::get, "/logo.png");
  ASSERT_TRUE(png);
  EXPECT_EQ(png->content_type, "image/png");
  EXPECT_EQ(png->body.size(), 10u);
  auto head = http_request(runner.port(), http::verb::head, "/index.html");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200u);
  EXPECT_EQ(head->content_length, std::to_string(index.size()));
  EXPECT_TRUE(head->body.empty());
  for (const std::string target :
       {"/nope.html", "/../etc/passwd", "/%2e%2e/etc/passwd", "/css/../index.html", "//etc/passwd",
        "/.hidden", "/late.js", "/css", "/css/", "*"}) {
    auto reply = http_request(runner.port(), http::verb::get, target);
    ASSERT_TRUE(reply) << target;
    EXPECT_EQ(reply->status, 404u) << target;
    EXPECT_EQ(reply->cache_control, "no-store");
  }
  for (const auto method : {http::verb::post, http::verb::put, http::verb::delete_}) {
    auto reply = http_request(runner.port(), method, "/");
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->status, 405u);
    EXPECT_EQ(reply->allow, "GET, HEAD");
  }
  EXPECT_EQ(runner.stats().http_requests, 5u + 10u + 3u);
}

TEST(FoxgloveServer, WithoutWebRootTheRootExplainsAndWebSocketWorks) {
  ServerRunner runner;
  auto root = http_request(runner.port(), http::verb::get, "/");
  ASSERT_TRUE(root);
  EXPECT_EQ(root->status, 404u);
  EXPECT_NE(root->body.find("not installed"), std::string::npos) << root->body;
  asio::io_context io;
  WsClient client(io);
  EXPECT_TRUE(client.connect(runner.port()) && client.read_greeting());
}

TEST(FoxgloveServer, MissingWebRootThrows) {
  asio::io_context io;
  ServerOptions options;
  options.port = 0;
  options.web_root = "/nonexistent/ffteleop/web";
  try {
    FoxgloveServer server(io, options, test_channels());
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ffteleop/web"), std::string::npos);
  }
}

// ------------------------------------------------------------- binding

// The LISTEN socket of `port` in /proc/net/tcp: its local address, hex.
std::string listening_address(std::uint16_t port) {
  std::ifstream in("/proc/net/tcp");
  std::string line;
  std::getline(in, line);  // header
  char want[8];
  std::snprintf(want, sizeof want, "%04X", port);
  for (int i = 0; i < 100'000 && std::getline(in, line); ++i) {
    std::istringstream fields(line);
    std::string slot, local, remote, state;
    fields >> slot >> local >> remote >> state;
    if (state == "0A" && local.size() == 13 && local.substr(9) == want) return local.substr(0, 8);
  }
  return "";
}

TEST(FoxgloveServer, BindsToLoopbackByDefaultAndNamesTheAddressOnFailure) {
  EXPECT_EQ(ServerOptions{}.bind_address, "127.0.0.1");
  EXPECT_EQ(ServerOptions{}.port, 8765);
  ServerRunner runner;                                      // default options but port 0
  EXPECT_EQ(listening_address(runner.port()), "0100007F");  // 127.0.0.1

  asio::io_context io;
  ServerOptions taken;
  taken.port = runner.port();
  try {
    FoxgloveServer second(io, taken, test_channels());
    ADD_FAILURE() << "bound a port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(runner.port()) + ": "),
              std::string::npos)
        << e.what();
  }
  ServerOptions bad;
  bad.bind_address = "not-an-address";
  bad.port = 0;
  EXPECT_THROW(FoxgloveServer(io, bad, test_channels()), std::runtime_error);
  ServerOptions any;
  any.port = 0;
  EXPECT_THROW(FoxgloveServer(io, any, {{0, "/x", "protobuf", "x", "protobuf", ""}}),
               std::invalid_argument);
}

TEST(FoxgloveServer, StopClosesClientsAndRunReturns) {
  auto runner = std::make_unique<ServerRunner>();
  Publisher publisher(runner->server(), 1, 50);
  asio::io_context io;
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<WsClient>(io));
    ASSERT_TRUE(clients.back()->connect(runner->port()) && clients.back()->subscribe(1, 1));
  }
  WsClient idle(io);  // mid-handshake: TCP only
  ASSERT_TRUE(idle.connect_tcp(runner->port()));
  ASSERT_TRUE(read_data(*clients[0]));
  EXPECT_TRUE(runner->stop());
  for (auto& c : clients) {
    bool ended = false;
    for (int i = 0; i < 10'000 && !ended; ++i) ended = !c->read(3s);
    EXPECT_TRUE(ended && !c->timed_out());
  }
  publisher.stop();
  runner.reset();
}

// ------------------------------------------------------------------ load

TEST(FoxgloveServerLoad, ClientThatNeverReadsStaysBoundedAndOthersKeepUp) {
  constexpr std::size_t kPayload = 8 * 1024;
  constexpr std::uint64_t kMessages = 4000;  // 4 s at 1 kHz: 32 MiB per subscriber
  ServerOptions options;
  ASSERT_EQ(options.client_queue_bytes, 4u << 20);  // the default: 0.5 s of this stream
  ServerRunner runner(options);
  asio::io_context io;
  WsClient slow(io), reader(io);
  ASSERT_TRUE(slow.connect(runner.port(), 64 * 1024) && slow.read_greeting());
  ASSERT_TRUE(slow.subscribe(1, 1));
  ASSERT_TRUE(reader.connect(runner.port()) && reader.read_greeting());
  ASSERT_TRUE(reader.subscribe(2, 1));
  std::this_thread::sleep_for(100ms);  // the subscriptions reach the server
  reader.start_tallying(2);
  auto work = asio::make_work_guard(io);
  io.restart();  // run_until() may have left it stopped
  std::thread client_thread([&] { io.run(); });
  const std::size_t rss_before = rss_bytes();
  std::size_t rss_peak = rss_before;
  {
    Publisher publisher(runner.server(), 1, kPayload, kMessages);
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (publisher.count() < kMessages && std::chrono::steady_clock::now() < deadline) {
      rss_peak = std::max(rss_peak, rss_bytes());
      std::this_thread::sleep_for(50ms);
    }
  }
  EXPECT_TRUE(eventually([&] { return reader.tally().last_seq + 1 >= kMessages; }, 5s));
  rss_peak = std::max(rss_peak, rss_bytes());
  const Tally t = reader.tally();
  const ServerStats stats = runner.stats();
  const double received = static_cast<double>(t.frames) / kMessages;
  std::printf(
      "slow client: published %llu, reader got %llu (%.2f %%, gaps %llu), dropped %llu, "
      "sent %llu, RSS %.1f -> peak %.1f MiB\n",
      static_cast<unsigned long long>(stats.messages_published),
      static_cast<unsigned long long>(t.frames), 100.0 * received,
      static_cast<unsigned long long>(t.gaps),
      static_cast<unsigned long long>(stats.messages_dropped),
      static_cast<unsigned long long>(stats.messages_sent), rss_before / 1048576.0,
      rss_peak / 1048576.0);
  EXPECT_GE(received, 0.99);
  EXPECT_EQ(t.malformed, 0u);
  EXPECT_EQ(t.disorder, 0u);
  // The slow client's queue (4 MiB) and the kernel's socket buffers hold
  // about 9 MiB; the rest of its 32 MiB is dropped, not kept: an unbounded
  // queue would grow the process by about 27 MiB.
  EXPECT_GE(stats.messages_dropped, kMessages / 2);
  if (kRssMeaningful) {
    EXPECT_LT(rss_peak - rss_before, 12u << 20);
  }
  work.reset();
  io.stop();
  client_thread.join();
  // What the slow client finally reads: its frames in order, then the warning.
  Tally slow_seen;
  bool warned = false;
  std::uint64_t last = 0;
  for (int i = 0; i < 20'000 && !warned; ++i) {
    auto frame = slow.read(2s);
    if (!frame) break;
    if (!frame->binary) {
      auto v = json::parse(frame->data);
      warned = v.value && op_of(*v.value) == "status" && v.value->find("level")->number == 1;
      continue;
    }
    const std::uint64_t seq = read_le(frame->data, 13, 8);
    if (slow_seen.frames++ > 0 && seq != last + 1) ++slow_seen.gaps;
    last = seq;
  }
  EXPECT_TRUE(warned) << "no 'client too slow' status after " << slow_seen.frames << " frames";
  EXPECT_EQ(slow_seen.gaps, 0u);  // the newest were dropped, the queued ones kept their order
  std::printf("slow client read %llu frames before the warning\n",
              static_cast<unsigned long long>(slow_seen.frames));
}

TEST(FoxgloveServerLoad, HundredClientsAllReceive) {
  constexpr int kClients = 100;
  ServerRunner runner;
  Publisher publisher(runner.server(), 1, 64);
  asio::io_context io;
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int i = 0; i < kClients; ++i) {
    clients.push_back(std::make_unique<WsClient>(io));
    ASSERT_TRUE(clients.back()->connect(runner.port())) << i;
    ASSERT_TRUE(clients.back()->read_greeting()) << i;
    ASSERT_TRUE(clients.back()->subscribe(static_cast<std::uint32_t>(i), 1)) << i;
  }
  for (int i = 0; i < kClients; ++i) clients[i]->start_tallying(static_cast<std::uint32_t>(i));
  EXPECT_EQ(runner.stats().clients_connected, static_cast<std::uint64_t>(kClients));
  auto work = asio::make_work_guard(io);
  io.restart();  // run_until() may have left it stopped
  std::thread client_thread([&] { io.run(); });
  std::this_thread::sleep_for(1s);
  // Then the backlog drains (on a slow or sanitized build it would grow while
  // the publisher went on: 100,000 frames/s in all).
  publisher.stop();
  const std::uint64_t target = publisher.count() - 1;
  const auto catch_up_start = std::chrono::steady_clock::now();
  const bool all = eventually(
      [&] {
        for (auto& c : clients) {
          if (c->tally().last_seq < target) return false;
        }
        return true;
      },
      40s);  // 0.3-0.8 s measured, 10 s with ASan on a loaded machine
  EXPECT_TRUE(all);
  const double catch_up_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - catch_up_start).count();
  std::uint64_t min_frames = UINT64_MAX;
  for (int i = 0; i < kClients; ++i) {
    const Tally t = clients[i]->tally();
    EXPECT_EQ(t.gaps, 0u) << i;
    EXPECT_EQ(t.malformed, 0u) << i;
    EXPECT_EQ(t.disorder, 0u) << i;
    EXPECT_GE(t.frames, 500u) << i;
    min_frames = std::min(min_frames, t.frames);
  }
  std::printf("100 clients: each got >= %llu frames, caught up in %.2f s, dropped %llu\n",
              static_cast<unsigned long long>(min_frames), catch_up_s,
              static_cast<unsigned long long>(runner.stats().messages_dropped));
  EXPECT_EQ(runner.stats().messages_dropped, 0u);
  work.reset();
  io.stop();
  client_thread.join();
}

TEST(FoxgloveServerLoad, ThousandConnectLeaveCycles) {
  ServerRunner runner;
  Publisher publisher(runner.server(), 1, 256);
  const std::size_t rss_before = rss_bytes();
  asio::io_context io;
  const std::string partial_upgrade =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Ver";
  int failures = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 1000 && std::chrono::steady_clock::now() - start < 60s; ++i) {
    WsClient c(io);
    bool ok = c.connect_tcp(runner.port());
    switch (i % 5) {
      case 0:  // leaves right after connecting
        break;
      case 1:  // leaves mid-handshake
        c.write_raw(partial_upgrade);
        break;
      case 2:  // handshake, then the TCP connection drops
        ok = ok && c.handshake(runner.port());
        break;
      case 3:  // leaves mid-subscribe: the request sent, nothing read
        ok = ok && c.handshake(runner.port()) && c.subscribe(1, 1);
        break;
      case 4:  // a whole session, closed properly
        ok = ok && c.handshake(runner.port()) && c.subscribe(1, 1) && read_data(c) && c.close_ws();
        break;
    }
    if (!ok) ++failures;
    c.close_tcp();
  }
  EXPECT_EQ(failures, 0);
  EXPECT_TRUE(eventually([&] { return runner.stats().clients_connected == 0; }, 5s))
      << runner.stats().clients_connected << " still connected";
  EXPECT_EQ(runner.stats().clients_total, 600u);
  const std::size_t rss_after = rss_bytes();
  std::printf("1000 cycles: %.1f s, RSS %.1f -> %.1f MiB\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
              rss_before / 1048576.0, rss_after / 1048576.0);
  if (kRssMeaningful) {
    EXPECT_LT(rss_after, rss_before + (16u << 20));
  }
  // Still serving.
  WsClient last(io);
  ASSERT_TRUE(last.connect(runner.port()) && last.read_greeting() && last.subscribe(1, 1));
  EXPECT_TRUE(read_data(last));
  auto page = http_request(runner.port(), http::verb::get, "/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 404u);
}

}  // namespace
