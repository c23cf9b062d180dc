// count_records NAME=RECORDING...: what `ffteleop export` must write for these
// recordings, computed here without the export code (docs/view.md "Export",
// "Tests"): per channel /NAME/<stream> the number of records read, and
// whether the stream's own stamps (its MCAP log times) never decrease in file
// order. One JSON object on stdout:
//   {"/master/command_sent": {"count": 16001, "monotonic": true}, ...}
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <variant>

#include "common/edge/record/recording_reader.hpp"

namespace {

using namespace ffteleop;

struct Stream {
  std::uint64_t count = 0;
  bool monotonic = true;
  std::int64_t last = 0;
  void add(std::int64_t stamp) {
    if (count > 0 && stamp < last) monotonic = false;
    last = stamp;
    ++count;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: count_records NAME=RECORDING...\n";
    return 2;
  }
  std::map<std::string, Stream> streams;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::size_t eq = arg.find('=');
    if (eq == std::string::npos) {
      std::cerr << "count_records: " << arg << ": not NAME=RECORDING\n";
      return 2;
    }
    const std::string prefix = "/" + arg.substr(0, eq) + "/";
    RecordingReader reader(arg.substr(eq + 1));
    streams[prefix + "header"].add(reader.header().start_realtime_ns);
    while (const auto body = reader.next()) {
      if (const auto* e = std::get_if<SentCommandEntry>(&*body)) {
        streams[prefix + "command_sent"].add(e->send_stamp_ns);
      } else if (const auto* e = std::get_if<ReceivedCommandEntry>(&*body)) {
        streams[prefix + "command_received"].add(e->reception_stamp_ns);
      } else if (const auto* e = std::get_if<SentStateEntry>(&*body)) {
        streams[prefix + "state_sent"].add(e->state.stamp_ns);
      } else if (const auto* e = std::get_if<ReceivedStateEntry>(&*body)) {
        streams[prefix + "state_received"].add(e->reception_stamp_ns);
      } else if (const auto* e = std::get_if<SlaveStepEntry>(&*body)) {
        streams[prefix + "slave_step"].add(e->stamp_ns);
      } else if (const auto* e = std::get_if<EventEntry>(&*body)) {
        streams[prefix + "event"].add(e->stamp_ns);
      }
    }
  }
  std::string out = "{";
  for (const auto& [topic, s] : streams) {
    if (out.size() > 1) out += ",\n ";
    out += "\"" + topic + "\": {\"count\": " + std::to_string(s.count) +
           ", \"monotonic\": " + (s.monotonic ? "true" : "false") + "}";
  }
  std::cout << out << "}\n";
  return 0;
}
