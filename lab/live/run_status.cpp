#include "lab/live/run_status.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/network_options.hpp"
#include "common/edge/dds/participant.hpp"
#include "lab/live/status_line.hpp"

namespace ffteleop {

namespace {

// ffteleop-view's state reader profile: best effort, KEEP_LAST 8, no
// deadline and no liveliness request (a late sample is no fault here).
constexpr const char* kStateReaderProfile = "ffteleop_view_state_reader";

std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

struct RunStatus::Impl {
  RunStatusSettings settings;
  std::FILE* out = nullptr;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::condition_variable cv;
  bool stop = false;
  std::thread thread;

  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::StateReader> states;
  std::unique_ptr<dds::NetemStatsReader> netem_stats;  // with netem only
  std::array<dds::Received<SlaveState>, 16> buffer;
  std::array<dds::Received<dds::NetemStatsSample>, 8> stats_buffer;
  StatusSnapshot snapshot;
  std::int64_t latest_reception_ns = 0;

  // Once per process (`ffteleop run --controller all` has a watcher per run),
  // on a line of its own before the status line starts.
  void say_once(const std::string& why) {
    static std::atomic<bool> said{false};
    if (said.exchange(true)) return;
    std::fprintf(out, "\rstatus: %s: elapsed time only\x1b[K\n", why.c_str());
    std::fflush(out);
  }

  void join_dds() {
    dds::ParticipantOptions options;
    options.domain_id = settings.master_domain;
    options.name = "ffteleop-status";
    if (!settings.secure_dir.empty()) {
      options.network.secure_dir = settings.secure_dir;
      options.network.identity = "view";
      // The material every program checks before joining (no view.crt, ...).
      if (const auto why = dds::find_problem(options.network)) {
        snapshot.watching = false;
        say_once(*why);
        return;
      }
    }
    try {
      participant = std::make_unique<dds::Participant>(options);
      states = std::make_unique<dds::StateReader>(*participant, kStateReaderProfile);
    } catch (const dds::DdsError& e) {
      states.reset();
      participant.reset();
      snapshot.watching = false;
      say_once(std::string("no DDS reader (") + e.what() + ")");
      return;
    }
    if (!settings.netem) return;
    try {
      netem_stats = std::make_unique<dds::NetemStatsReader>(*participant);
    } catch (const dds::DdsError& e) {
      snapshot.netem = false;
      std::fprintf(out, "\rstatus: no netem statistics (%s)\x1b[K\n", e.what());
      std::fflush(out);
    }
  }

  void poll() {
    if (!states) return;
    for (;;) {
      const std::size_t n = states->take(buffer);
      for (std::size_t i = 0; i < n; ++i) {
        const dds::Received<SlaveState>& r = buffer[i];
        if (!r.wire_valid) continue;
        snapshot.slave_status = r.sample.status;
        snapshot.measured_force_n = r.sample.measured_force_n;
        snapshot.round_trip_ms =
            r.sample.command_stamp_ns > 0
                ? std::optional<double>(
                      static_cast<double>(r.reception_stamp_ns - r.sample.command_stamp_ns) * 1e-6)
                : std::nullopt;
        latest_reception_ns = r.reception_stamp_ns;
      }
      if (n < buffer.size()) break;
    }
    if (!netem_stats) return;
    for (;;) {
      const std::size_t n = netem_stats->take(stats_buffer);
      for (std::size_t i = 0; i < n; ++i) {
        const dds::Received<dds::NetemStatsSample>& r = stats_buffer[i];
        if (!r.wire_valid) continue;
        (r.sample.direction == dds::NetemDirection::kForward ? snapshot.netem_forward_drops
                                                             : snapshot.netem_backward_drops) =
            r.sample.dropped;
      }
      if (n < stats_buffer.size()) break;
    }
  }

  void draw() {
    snapshot.elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    snapshot.state_age_s = latest_reception_ns > 0
                               ? static_cast<double>(realtime_ns() - latest_reception_ns) * 1e-9
                               : 0.0;
    std::string line = format_status_line(snapshot);
    // Cut to the terminal's width: a line that wraps is not redrawn in place.
    winsize size{};
    if (::ioctl(::fileno(out), TIOCGWINSZ, &size) == 0 && size.ws_col > 1 &&
        line.size() >= size.ws_col) {
      line.resize(size.ws_col - 1);
    }
    std::fprintf(out, "\r%s\x1b[K", line.c_str());
    std::fflush(out);
  }

  void run() {
    join_dds();
    std::unique_lock lock(mutex);
    // A line at once, then one per second of the run (polled at 10 Hz so a
    // burst beyond the reader's depth is never kept waiting).
    int drawn = -1;
    while (!stop) {
      lock.unlock();
      poll();
      const double elapsed_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (static_cast<int>(elapsed_s) > drawn) {
        drawn = static_cast<int>(elapsed_s);
        draw();
      }
      lock.lock();
      cv.wait_for(lock, std::chrono::milliseconds(100), [this] { return stop; });
    }
    lock.unlock();
    poll();
    draw();
    std::fputc('\n', out);
    std::fflush(out);
    netem_stats.reset();
    states.reset();
    participant.reset();
  }
};

RunStatus::RunStatus(const RunStatusSettings& settings, std::FILE* out)
    : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
  impl_->out = out;
  impl_->snapshot.label = settings.label;
  impl_->snapshot.duration_s = settings.duration_s;
  impl_->snapshot.netem = settings.netem;
  impl_->thread = std::thread([impl = impl_.get()] { impl->run(); });
}

RunStatus::~RunStatus() {
  {
    const std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->cv.notify_all();
  impl_->thread.join();
}

}  // namespace ffteleop
