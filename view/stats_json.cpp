#include "view/stats_json.hpp"

#include <cstdio>
#include <sstream>

namespace ffteleop::view {

namespace {

// Topics are ours ("/master/state"): nothing to escape but to be safe with
// any future name, quotes, backslashes and control characters are.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string stats_json(const std::vector<ChannelCount>& channels, const ServerStats& server,
                       int stop_signal, double run_s) {
  std::ostringstream o;
  o << "{\"channels\": {";
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const ChannelCount& c = channels[i];
    o << (i ? ", " : "") << quoted(c.topic) << ": {\"id\": " << c.id
      << ", \"received\": " << c.received << ", \"published\": " << c.published
      << ", \"rejected\": " << c.rejected << ", \"matched\": " << c.matched << "}";
  }
  o << "}, \"server\": {\"clients_connected\": " << server.clients_connected
    << ", \"clients_total\": " << server.clients_total
    << ", \"clients_refused\": " << server.clients_refused
    << ", \"messages_published\": " << server.messages_published
    << ", \"messages_sent\": " << server.messages_sent
    << ", \"messages_dropped\": " << server.messages_dropped
    << ", \"protocol_errors\": " << server.protocol_errors
    << ", \"http_requests\": " << server.http_requests << "}, \"stop_signal\": " << stop_signal
    << ", \"run_s\": " << run_s << "}";
  return o.str();
}

}  // namespace ffteleop::view
