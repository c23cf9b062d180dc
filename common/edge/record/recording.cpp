#include "common/edge/record/recording.hpp"

#include <unistd.h>

#include <climits>
#include <ctime>

#include "ffteleop/version.hpp"

namespace ffteleop {

std::string_view event_kind_name(EventKind kind) {
  switch (kind) {
    case EventKind::kStart:
      return "start";
    case EventKind::kStop:
      return "stop";
    case EventKind::kDeadlineMissed:
      return "deadline_missed";
    case EventKind::kLivelinessLost:
      return "liveliness_lost";
    case EventKind::kLivelinessRecovered:
      return "liveliness_recovered";
    case EventKind::kPeerMatched:
      return "peer_matched";
    case EventKind::kPeerLost:
      return "peer_lost";
    case EventKind::kStatusChanged:
      return "status_changed";
    case EventKind::kStaleCommand:
      return "stale_command";
    case EventKind::kLoopOverrun:
      return "loop_overrun";
    case EventKind::kSampleRejected:
      return "sample_rejected";
    case EventKind::kWriterDropped:
      return "writer_dropped";
    case EventKind::kInfo:
      return "info";
    case EventKind::kWriterFailed:
      return "writer_failed";
  }
  return "unknown";
}

std::string_view read_stop_name(ReadStop stop) {
  switch (stop) {
    case ReadStop::kNone:
      return "reading";
    case ReadStop::kEndOfFile:
      return "end_of_file";
    case ReadStop::kTruncated:
      return "truncated";
    case ReadStop::kCorrupt:
      return "corrupt";
    case ReadStop::kIoError:
      return "io_error";
  }
  return "?";
}

std::int64_t realtime_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

RecordingHeader this_process_header() {
  RecordingHeader h;
  h.ffteleop_version = kVersion;
  char host[HOST_NAME_MAX + 1] = {};
  if (gethostname(host, sizeof host - 1) == 0) h.host = host;
  h.pid = getpid();
  h.start_realtime_ns = realtime_now_ns();
  return h;
}

void Recording::add(RecordBody body) {
  std::visit(
      [this](auto&& e) {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, SentCommandEntry>) {
          commands_sent.push_back(std::move(e));
        } else if constexpr (std::is_same_v<T, ReceivedCommandEntry>) {
          commands_received.push_back(std::move(e));
        } else if constexpr (std::is_same_v<T, SentStateEntry>) {
          states_sent.push_back(std::move(e));
        } else if constexpr (std::is_same_v<T, ReceivedStateEntry>) {
          states_received.push_back(std::move(e));
        } else if constexpr (std::is_same_v<T, SlaveStepEntry>) {
          slave_steps.push_back(std::move(e));
        } else {
          static_assert(std::is_same_v<T, EventEntry>);
          events.push_back(std::move(e));
        }
      },
      std::move(body));
}

}  // namespace ffteleop
