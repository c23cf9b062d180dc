#include "tests/support/stall_evidence.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>
#include <stdexcept>

namespace ffteleop::testing {
namespace {

constexpr std::int64_t kDefaultPeriodNs = 1'000'000;

std::string milliseconds(std::int64_t ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", static_cast<double>(ns) * 1e-6);
  return text;
}

// Gaps of more than `threshold_ns` between consecutive stamps of one loop.
void add_gaps(const std::vector<std::int64_t>& stamps, const char* what, std::int64_t threshold_ns,
              std::vector<Stall>& out) {
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    const std::int64_t gap_ns = stamps[i] - stamps[i - 1];
    if (gap_ns > threshold_ns) {
      out.push_back({stamps[i - 1], stamps[i], gap_ns,
                     "no " + std::string(what) + " for " + milliseconds(gap_ns) + " ms"});
    }
  }
}

}  // namespace

std::vector<Stall> find_stalls(const Recording& recording, std::int64_t threshold_ns) {
  const std::int64_t period_ns =
      recording.header.loop_period_ns > 0 ? recording.header.loop_period_ns : kDefaultPeriodNs;
  std::vector<Stall> found;
  for (const EventEntry& e : recording.events) {
    if (e.kind != EventKind::kLoopOverrun || !(e.value > 0)) continue;
    const double length = e.value * static_cast<double>(period_ns);
    if (!(length > static_cast<double>(threshold_ns))) continue;
    const auto length_ns = static_cast<std::int64_t>(std::min(length, 1e18));
    char ticks[32];
    std::snprintf(ticks, sizeof ticks, "%g", e.value);
    found.push_back({e.stamp_ns - length_ns, e.stamp_ns, length_ns,
                     "LOOP_OVERRUN " + std::string(ticks) + " ticks"});
  }
  std::vector<std::int64_t> stamps;
  stamps.reserve(recording.slave_steps.size());
  for (const SlaveStepEntry& s : recording.slave_steps) stamps.push_back(s.stamp_ns);
  add_gaps(stamps, "slave step", threshold_ns, found);
  stamps.clear();
  for (const SentCommandEntry& c : recording.commands_sent) stamps.push_back(c.send_stamp_ns);
  add_gaps(stamps, "command sent", threshold_ns, found);

  // One stall per window: an overrun and the gap it leaves are the same stall.
  std::sort(found.begin(), found.end(),
            [](const Stall& a, const Stall& b) { return a.start_ns < b.start_ns; });
  std::vector<Stall> merged;
  for (Stall& s : found) {
    if (!merged.empty() && s.start_ns <= merged.back().end_ns) {
      Stall& m = merged.back();
      m.end_ns = std::max(m.end_ns, s.end_ns);
      m.length_ns = std::max(m.length_ns, s.length_ns);
      m.what += "; " + s.what;
    } else {
      merged.push_back(std::move(s));
    }
  }
  return merged;
}

std::vector<InjectedPause> parse_injected_pauses(std::string_view text) {
  std::vector<InjectedPause> pauses;
  std::istringstream in{std::string(text)};
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    InjectedPause p;
    if (!(fields >> p.recording >> p.from_ns >> p.to_ns) || p.to_ns < p.from_ns) {
      throw std::invalid_argument("line " + std::to_string(number) +
                                  ": expected <recording> <from_ns> <to_ns> <what>, got \"" + line +
                                  "\"");
    }
    std::getline(fields >> std::ws, p.what);
    pauses.push_back(std::move(p));
  }
  return pauses;
}

std::string format_injected_pause(const InjectedPause& pause) {
  std::string what = pause.what;
  std::replace(what.begin(), what.end(), '\n', ' ');
  return pause.recording + " " + std::to_string(pause.from_ns) + " " + std::to_string(pause.to_ns) +
         " " + what;
}

std::vector<Stall> drop_injected(const std::vector<Stall>& stalls, std::string_view recording_file,
                                 const std::vector<InjectedPause>& pauses,
                                 std::vector<Stall>* injected) {
  std::vector<Stall> evidence;
  for (const Stall& s : stalls) {
    const bool caused = std::any_of(pauses.begin(), pauses.end(), [&](const InjectedPause& p) {
      return p.recording == recording_file && s.start_ns <= p.to_ns && p.from_ns <= s.end_ns;
    });
    if (!caused) {
      evidence.push_back(s);
    } else if (injected != nullptr) {
      injected->push_back(s);
    }
  }
  return evidence;
}

std::string process_name(const RecordingHeader& header) {
  return (header.role.empty() ? std::string("unknown") : header.role) + " pid " +
         std::to_string(header.pid);
}

std::string format_wall_time(std::int64_t realtime_ns) {
  std::int64_t seconds = realtime_ns / 1'000'000'000;
  std::int64_t ms = (realtime_ns % 1'000'000'000) / 1'000'000;
  if (ms < 0) {
    ms += 1000;
    seconds -= 1;
  }
  const std::time_t t = static_cast<std::time_t>(seconds);
  std::tm utc{};
  if (gmtime_r(&t, &utc) == nullptr) return std::to_string(realtime_ns) + " ns";
  char text[64];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03" PRId64 " UTC", ms);
  return text;
}

std::string format_stall(const std::string& file, const RecordingHeader& header,
                         const Stall& stall) {
  std::string line = file + ": " + process_name(header) + ": " + format_wall_time(stall.start_ns);
  if (header.start_realtime_ns > 0) {
    char offset[48];
    std::snprintf(offset, sizeof offset, " (+%.3f s into the recording)",
                  static_cast<double>(stall.start_ns - header.start_realtime_ns) * 1e-9);
    line += offset;
  }
  return line + ": stall of " + milliseconds(stall.length_ns) + " ms (" + stall.what + ")";
}

}  // namespace ffteleop::testing
