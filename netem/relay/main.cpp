// ffteleop-netem: the delay/jitter/loss injector between master and slave.
// It joins the master-side domain (readers of commands, writer of states) and
// the slave-side domain (the reverse), and forwards each sample at the instant
// its direction's impairment engine schedules, on one Boost.Asio thread:
//  * Fast DDS's receive threads only post "data available" to that thread;
//  * it takes the samples, asks the engine (RelayLink) for each one's fate and
//    arms an absolute-time steady_timer (CLOCK_MONOTONIC) for the earliest
//    release; at release it writes the samples unchanged (seq and stamps kept);
//  * SIGUSR1 re-reads --config and switches specs without a restart; the file
//    and its traces are read and parsed on a thread of their own, so that a
//    slow file never stalls forwarding;
//  * SIGINT, SIGTERM and SIGHUP (a closed terminal) stop it, printing the
//    statistics (also every few seconds);
//  * once a second (--publish-stats-s) a timer of the same thread publishes
//    both directions' statistics on ffteleop/netem_stats on the master-side
//    domain, for viewers (docs/interfaces.md); the write only queues the
//    sample (an asynchronous writer), never on the release path.
// With --rt/--cpu, only the forwarding thread is made SCHED_FIFO and pinned,
// once both participants (and so Fast DDS's threads) exist; its notices go
// through a live::NoticeQueue, printed by a thread of its own
// (docs/realtime.md).
// The master side is offered only once the slave side has matched, so that a
// master, which starts once matched, loses no command to the slave's discovery.
#include <sys/prctl.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "common/edge/cli/network_cli.hpp"
#include "common/edge/cli/program_options.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/dds/endpoints.hpp"
#include "common/edge/live/loop_program.hpp"
#include "common/edge/rt/realtime.hpp"
#include "common/edge/rt/stream_id.hpp"
#include "netem/engine/netem_links.hpp"
#include "netem/relay/relay_config.hpp"
#include "netem/relay/relay_link.hpp"
#include "netem/relay/relay_stats.hpp"

namespace ffteleop::netem {
namespace {

namespace asio = boost::asio;
namespace po = boost::program_options;

// The config and the traces it names, refusing a config that is no regular
// file: a FIFO would block the read, a device would be read for ever.
// (load_trace() refuses such traces itself.)
RelayImpairments load_config(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw ConfigError(path + ": not a regular file" +
                      (S_ISFIFO(st.st_mode)  ? " (a FIFO)"
                       : S_ISCHR(st.st_mode) ? " (a character device)"
                       : S_ISDIR(st.st_mode) ? " (a directory)"
                                             : ""));
  }
  return load_relay_config(path);
}

// SIGHUP stops like SIGINT and SIGTERM, with the handler that
// rt::install_stop_signals() gives them; SIGUSR1 (reload) is ignored while the
// forwarding loop is not there to take it, rather than ending the process.
void install_signals_outside_loop() {
  rt::install_stop_signals();
  struct sigaction stop {};
  sigaction(SIGINT, nullptr, &stop);
  sigaction(SIGHUP, &stop, nullptr);
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGUSR1, &ignore, nullptr);
}

// Re-reads the config on SIGUSR1 off the forwarding thread: a worker thread
// reads and parses the file and its traces, then posts the result (or why it
// failed) to the forwarding thread, which switches the specs. One reload at a
// time. A worker still reading at exit is left behind (detached): it posts
// nothing once the loop is gone.
class Reloader {
 public:
  using Apply = std::function<void(const RelayImpairments&)>;

  Reloader(asio::io_context& io, std::string path, Apply apply, live::NoticeQueue& notices)
      : shared_(std::make_shared<Shared>()),
        path_(std::move(path)),
        apply_(std::move(apply)),
        notices_(notices) {
    shared_->io = &io;
  }
  Reloader(const Reloader&) = delete;
  Reloader& operator=(const Reloader&) = delete;

  ~Reloader() {
    bool done = true;
    {
      const std::lock_guard<std::mutex> lock(shared_->mutex);
      shared_->io = nullptr;
      done = shared_->done;
    }
    if (!worker_.joinable()) return;
    if (done) {
      worker_.join();
    } else {
      std::cerr << "ffteleop-netem: SIGUSR1: a reload of " << path_
                << " is still reading; not waiting for it" << std::endl;
      worker_.detach();
    }
  }

  // On the forwarding thread.
  void request() {
    if (path_.empty()) {
      notices_.push("SIGUSR1: no --config to re-read");
      return;
    }
    if (busy_) {
      notices_.pushf("SIGUSR1: the previous reload is still reading %s; this one is ignored",
                     path_.c_str());
      return;
    }
    if (worker_.joinable()) worker_.join();  // finished: it posted its result
    busy_ = true;
    shared_->done = false;
    worker_ = std::thread([this, shared = shared_, path = path_] {
      rt::reset_thread_to_normal();  // started by the real-time forwarding thread
      auto update = std::make_shared<std::optional<RelayImpairments>>();
      std::string error;
      try {
        *update = load_config(path);
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "unknown error";
      }
      const std::lock_guard<std::mutex> lock(shared->mutex);
      shared->done = true;
      if (shared->io == nullptr) return;  // the loop is gone, and `this` with it
      asio::post(*shared->io, [this, update, error] { finish(*update, error); });
    });
  }

 private:
  struct Shared {
    std::mutex mutex;
    asio::io_context* io = nullptr;  // null once the Reloader is gone
    bool done = true;
  };

  // On the forwarding thread: keep forwarding with the old specs on any error.
  void finish(const std::optional<RelayImpairments>& update, const std::string& error) {
    busy_ = false;
    if (!update) {
      notices_.pushf("SIGUSR1: kept the running specs: %s", error.c_str());
      return;
    }
    try {
      apply_(*update);
      notices_.pushf(
          "SIGUSR1: new specs from %s%s%s%s%s%s%s", path_.c_str(),
          update->forward ? " forward '" : "", update->forward ? update->forward->text.c_str() : "",
          update->forward ? "'" : "", update->backward ? " backward '" : "",
          update->backward ? update->backward->text.c_str() : "", update->backward ? "'" : "");
    } catch (const std::exception& e) {
      notices_.pushf("SIGUSR1: kept the running specs: %s", e.what());
    }
  }

  std::shared_ptr<Shared> shared_;
  std::string path_;
  Apply apply_;
  live::NoticeQueue& notices_;
  bool busy_ = false;  // forwarding thread only
  std::thread worker_;
};

struct NetemOptions {
  int master_domain = 0;
  int slave_domain = 1;
  std::string forward_text;  // from --forward, else the config, else none
  std::string backward_text;
  std::string config_path;
  std::string dds_profiles;
  std::string stats_json_path;
  double stats_interval_s = 5.0;
  double publish_stats_s = 1.0;
  double duration_s = 0.0;
  int wait_for_slave_ms = 0;
  rt::RtOptions rt;
  RelayImpairments impairments;
  NetworkCli network_cli;
  dds::NetworkOptions network;  // both sides

  bool parse(int argc, char** argv) {
    po::options_description options(
        "Usage: ffteleop-netem [options]\n\n"
        "Forwards ffteleop/command from the master-side domain to the slave-side domain\n"
        "and ffteleop/state back, each through its own tc-netem style impairment, e.g.\n"
        "  ffteleop-netem --forward 'delay 100ms' --backward 'delay 100ms 10ms loss 1%'\n"
        "A spec may also be a schedule: '0s delay 100ms; 10s delay 100ms loss 100%'.\n"
        "Under jitter, samples are reordered as Linux netem does; add 'reorder-policy fifo'\n"
        "to keep them in order. SIGUSR1 re-reads --config; SIGINT, SIGTERM and SIGHUP\n"
        "stop.\n\nOptions");
    options.add_options()("forward", po::value(&forward_text),
                          "impairment master -> slave (commands); default: none")(
        "backward", po::value(&backward_text),
        "impairment slave -> master (states); default: none")(
        "config", po::value(&config_path),
        "netem config (idl/netem.proto, text format): forward/backward; re-read on SIGUSR1")(
        "master-domain", po::value(&master_domain)->default_value(master_domain),
        "DDS domain of the master side")("slave-domain",
                                         po::value(&slave_domain)->default_value(slave_domain),
                                         "DDS domain of the slave side")(
        "dds-profiles", po::value(&dds_profiles), "Fast DDS XML profiles file")(
        "stats-interval-s", po::value(&stats_interval_s)->default_value(stats_interval_s),
        "print statistics this often (0: only at exit)")(
        "publish-stats-s", po::value(&publish_stats_s)->default_value(publish_stats_s),
        "publish both directions' statistics on DDS topic ffteleop/netem_stats (master-side "
        "domain) this often (0: never)")("stats-json", po::value(&stats_json_path),
                                         "write the final statistics as JSON here")(
        "duration", po::value(&duration_s)->default_value(duration_s),
        "stop after this many seconds of forwarding (0: until SIGINT/SIGTERM)")(
        "wait-for-slave-ms", po::value(&wait_for_slave_ms)->default_value(wait_for_slave_ms),
        "give up if no slave matches within this time (0: wait for ever)")(
        "rt", po::bool_switch(&rt.enabled),
        "SCHED_FIFO for the forwarding thread + mlockall (warns if not permitted)")(
        "rt-priority", po::value(&rt.priority)->default_value(rt.priority),
        "SCHED_FIFO priority with --rt")("cpu", po::value(&rt.cpu)->default_value(rt.cpu),
                                         "pin the forwarding thread to this CPU (-1: no pinning)")(
        "rt-dds-priority", po::value(&rt.dds_priority)->default_value(rt.dds_priority, "auto"),
        "with --rt: SCHED_FIFO priority of the DDS threads, on every CPU, below --rt-priority "
        "(auto: --rt-priority - 10; 0: normal scheduling)");
    network_cli.add_to(options, "netem");
    po::variables_map vm;
    if (!parse_command_line(argc, argv, options, "ffteleop-netem", vm)) return false;
    network = network_cli.resolve();
    if (master_domain == slave_domain) {
      throw po::error("--master-domain and --slave-domain must differ (both " +
                      std::to_string(master_domain) + "), or samples would bypass netem");
    }
    if (stats_interval_s < 0) throw po::error("--stats-interval-s must be >= 0");
    if (!(publish_stats_s >= 0) || publish_stats_s > 3600) {
      throw po::error("--publish-stats-s must be from 0 to 3600");
    }
    if (duration_s < 0) throw po::error("--duration must be >= 0");
    if (wait_for_slave_ms < 0) throw po::error("--wait-for-slave-ms must be >= 0");
    if (const std::string e = rt.dds_priority_error(); !e.empty()) throw po::error(e);
    if (!config_path.empty()) impairments = load_config(config_path);
    if (vm.count("forward")) impairments.forward = parse_direction(forward_text, "--forward");
    if (vm.count("backward")) impairments.backward = parse_direction(backward_text, "--backward");
    return true;
  }
};

Schedule schedule_of(const std::optional<DirectionImpairment>& d) {
  return d ? d->schedule : Schedule{};
}

std::string text_of(const std::optional<DirectionImpairment>& d) { return d ? d->text : ""; }

// One direction: the pure RelayLink plus its DDS reader, writer and timer.
template <typename Sample, typename Reader, typename Writer>
class Direction {
 public:
  Direction(std::string name, dds::NetemDirection direction, asio::io_context& io,
            std::int64_t start_ns, const std::optional<DirectionImpairment>& impairment,
            std::size_t wire_bytes)
      : name_(std::move(name)),
        io_(io),
        start_ns_(start_ns),
        link_(ImpairmentEngine(schedule_of(impairment)), wire_bytes),
        timer_(io) {
    published_.direction = direction;
    (void)published_.set_spec(text_of(impairment));
  }

  void connect(Reader& reader, Writer& writer) {
    reader_ = &reader;
    writer_ = &writer;
  }

  // From a Fast DDS thread: one drain at a time is queued.
  void on_data_available() {
    if (!drain_posted_.exchange(true)) asio::post(io_, [this] { drain(); });
  }

  void change(const DirectionImpairment& impairment) {
    link_.change(impairment.schedule);
    (void)published_.set_spec(impairment.text);
    release();  // the spec may have no delay any more
  }

  std::string line() { return stats_line(name_, link_.stats(), link_.in_flight()); }
  std::string json() { return stats_json(link_.stats(), link_.in_flight()); }

  // This direction's ffteleop/netem_stats sample now, with the publication's
  // identity; no allocation (a fixed-size sample kept here).
  const dds::NetemStatsSample& stats_sample(std::uint64_t stream_id, std::uint64_t seq,
                                            std::int64_t stamp_ns) {
    published_.stream_id = stream_id;
    published_.seq = seq;
    published_.stamp_ns = stamp_ns;
    published_.elapsed_ns = now_ns();
    fill_stats_sample(link_.stats(), link_.in_flight(), published_);
    return published_;
  }

 private:
  std::int64_t now_ns() const { return rt::monotonic_ns() - start_ns_; }

  void drain() {
    drain_posted_.store(false);
    if (reader_ == nullptr) return;
    std::size_t n;
    while ((n = reader_->take(batch_)) > 0) {
      const std::int64_t now = now_ns();
      // A sample with an undefined enum cannot be sent on as it came: not relayed.
      for (std::size_t i = 0; i < n; ++i) {
        if (batch_[i].wire_valid) link_.arrive(now, batch_[i].sample);
      }
    }
    release();
  }

  // Writes what is due, then arms the timer for the next release.
  void release() {
    link_.release_due(now_ns(), [this](const Sample& s) { return writer_->write(s); });
    const std::int64_t next = link_.next_release_ns();
    if (next == kNoRelease || (armed_ && armed_ns_ <= next)) return;
    armed_ = true;
    armed_ns_ = next;
    const std::uint64_t generation = ++generation_;
    timer_.expires_at(asio::steady_timer::time_point(std::chrono::nanoseconds(start_ns_ + next)));
    timer_.async_wait([this, generation](const boost::system::error_code& ec) {
      if (ec || generation != generation_) return;  // re-armed earlier meanwhile
      armed_ = false;
      release();
    });
  }

  std::string name_;
  asio::io_context& io_;
  std::int64_t start_ns_;
  RelayLink<Sample> link_;
  asio::steady_timer timer_;
  Reader* reader_ = nullptr;
  Writer* writer_ = nullptr;
  std::atomic<bool> drain_posted_{false};
  bool armed_ = false;
  std::int64_t armed_ns_ = 0;
  std::uint64_t generation_ = 0;
  std::array<dds::Received<Sample>, 64> batch_;
  dds::NetemStatsSample published_;
};

using CommandDirection = Direction<ForceCommand, dds::CommandReader, dds::CommandWriter>;
using StateDirection = Direction<SlaveState, dds::StateReader, dds::StateWriter>;

// Steady clock and CLOCK_MONOTONIC must be one clock for the absolute timers.
static_assert(std::chrono::steady_clock::is_steady);

bool wait_for_slave(const dds::CommandWriter& commands, const dds::StateReader& states,
                    const NetemOptions& options) {
  const std::int64_t give_up_ns =
      options.wait_for_slave_ms > 0
          ? rt::monotonic_ns() + std::int64_t{options.wait_for_slave_ms} * 1'000'000
          : 0;
  while (!rt::stop_requested()) {
    if (commands.wait_for_match(std::chrono::milliseconds(50)) &&
        states.wait_for_match(std::chrono::milliseconds(50))) {
      return true;
    }
    if (give_up_ns != 0 && rt::monotonic_ns() > give_up_ns) {
      throw std::runtime_error("no slave matched on DDS domain " +
                               std::to_string(options.slave_domain) + " within " +
                               std::to_string(options.wait_for_slave_ms) + " ms");
    }
  }
  return false;
}

int run(int argc, char** argv) {
  NetemOptions options;
  if (!options.parse(argc, argv)) return 0;
  live::LoopProgram program("ffteleop-netem", options.rt);
  install_signals_outside_loop();
  // Timer slack (50 µs by default for SCHED_OTHER) would delay every release.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);

  asio::io_context io(1);
  const std::int64_t start_ns = rt::monotonic_ns();
  CommandDirection forward("forward", dds::NetemDirection::kForward, io, start_ns,
                           options.impairments.forward, kForceCommandWireBytes);
  StateDirection backward("backward", dds::NetemDirection::kBackward, io, start_ns,
                          options.impairments.backward, kSlaveStateWireBytes);
  std::cerr << "ffteleop-netem: forward (commands, domain " << options.master_domain << " -> "
            << options.slave_domain << "): '"
            << (options.impairments.forward ? options.impairments.forward->text : "") << "'\n"
            << "ffteleop-netem: backward (states, domain " << options.slave_domain << " -> "
            << options.master_domain << "): '"
            << (options.impairments.backward ? options.impairments.backward->text : "") << "'"
            << std::endl;

  // Slave side first; the master side once the slave has matched.
  dds::Participant slave_side({options.slave_domain, options.dds_profiles, "",
                               "ffteleop-netem-slave-side", options.network});
  dds::CommandWriter command_out(slave_side);
  dds::StateReader state_in(slave_side, "ffteleop_netem_state_reader",
                            [&backward] { backward.on_data_available(); });
  if (!wait_for_slave(command_out, state_in, options)) return 0;
  dds::Participant master_side({options.master_domain, options.dds_profiles, "",
                                "ffteleop-netem-master-side", options.network});
  dds::StateWriter state_out(master_side);
  dds::CommandReader command_in(master_side, "ffteleop_netem_command_reader",
                                [&forward] { forward.on_data_available(); });
  forward.connect(command_in, command_out);
  backward.connect(state_in, state_out);
  // ffteleop/netem_stats where a viewer or `ffteleop run` watches. Never
  // fatal: a PKI whose netem identity may not publish it, or a profiles file
  // without the profile, costs the statistics only.
  std::unique_ptr<dds::NetemStatsWriter> stats_writer;
  if (options.publish_stats_s > 0) {
    try {
      stats_writer = std::make_unique<dds::NetemStatsWriter>(master_side);
    } catch (const std::exception& e) {
      std::cerr << "ffteleop-netem: not publishing ffteleop/netem_stats: " << e.what() << std::endl;
    }
  }
  const std::uint64_t stats_stream_id = draw_stream_id();
  std::uint64_t stats_published = 0;       // publications (both directions each)
  std::uint64_t stats_write_failures = 0;  // samples the writer refused
  std::int64_t stats_publish_max_ns = 0;   // longest publication on the forwarding thread
  std::cerr << "ffteleop-netem: slave matched on domain " << options.slave_domain << "; forwarding"
            << std::endl;

  // On the forwarding thread: through the notice queue (after the loop it
  // writes at once).
  auto print_stats = [&] {
    program.notices().push(forward.line());
    program.notices().push(backward.line());
  };

  Reloader reloader(
      io, options.config_path,
      [&](const RelayImpairments& update) {
        if (update.forward) forward.change(*update.forward);
        if (update.backward) backward.change(*update.backward);
      },
      program.notices());
  asio::signal_set signals(io, SIGINT, SIGTERM, SIGHUP);
  signals.add(SIGUSR1);
  int stop_signal = 0;
  std::function<void()> wait_signal = [&] {
    signals.async_wait([&](const boost::system::error_code& ec, int signal) {
      if (ec) return;
      if (signal != SIGUSR1) {
        stop_signal = signal;
        io.stop();
        return;
      }
      reloader.request();
      wait_signal();
    });
  };
  wait_signal();
  if (rt::stop_requested()) return 0;  // a signal before the signal_set took over

  asio::steady_timer stats_timer(io);
  std::function<void()> arm_stats = [&] {
    if (options.stats_interval_s <= 0) return;
    stats_timer.expires_after(
        std::chrono::milliseconds(static_cast<std::int64_t>(options.stats_interval_s * 1000)));
    stats_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec) return;
      print_stats();
      arm_stats();
    });
  };
  arm_stats();
  // Publishing: on this thread, between releases, on absolute instants (no
  // drift). A refused write is reported once, then only counted.
  asio::steady_timer publish_timer(io);
  const auto publish_period = std::chrono::nanoseconds(
      static_cast<std::int64_t>(std::llround(options.publish_stats_s * 1e9)));
  auto publish_stats = [&] {
    ++stats_published;
    const std::int64_t begin_ns = rt::monotonic_ns();
    const std::int64_t stamp = rt::realtime_ns();
    bool ok = stats_writer->write(forward.stats_sample(stats_stream_id, stats_published, stamp));
    ok = stats_writer->write(backward.stats_sample(stats_stream_id, stats_published, stamp)) && ok;
    stats_publish_max_ns = std::max(stats_publish_max_ns, rt::monotonic_ns() - begin_ns);
    if (ok) return;
    if (stats_write_failures++ == 0) {
      program.notices().push(
          "ffteleop/netem_stats: a write was refused (reported once; counted in --stats-json)");
    }
  };
  std::function<void()> arm_publish = [&] {
    // After a stall, the next one a period from now rather than a burst.
    const auto now = asio::steady_timer::clock_type::now();
    const auto next = publish_timer.expiry() + publish_period;
    publish_timer.expires_at(next > now ? next : now + publish_period);
    publish_timer.async_wait([&](const boost::system::error_code& ec) {
      if (ec) return;
      publish_stats();
      arm_publish();
    });
  };
  if (stats_writer) {
    publish_timer.expires_at(asio::steady_timer::clock_type::now());
    publish_stats();  // the specs at once, every counter 0 (seq 1)
    arm_publish();
  }
  asio::steady_timer end_timer(io);
  if (options.duration_s > 0) {
    end_timer.expires_after(
        std::chrono::milliseconds(static_cast<std::int64_t>(options.duration_s * 1000)));
    end_timer.async_wait([&](const boost::system::error_code& ec) {
      if (!ec) io.stop();
    });
  }
  forward.on_data_available();  // samples that came before the loop
  backward.on_data_available();
  // Every other thread exists now (Fast DDS's, the notice queue's): only this
  // one, the forwarding thread, becomes real-time.
  program.enter_realtime();
  io.run();
  // Shutting down: a signal now must not end the process before the statistics.
  signals.clear();
  install_signals_outside_loop();

  program.notices().stop();  // the loop's notices first, then these at once
  print_stats();
  if (!options.stats_json_path.empty()) {
    std::ofstream json(options.stats_json_path);
    json << "{\"forward\": " << forward.json() << ", \"backward\": " << backward.json()
         << ", \"netem_stats\": {\"publishing\": " << (stats_writer ? "true" : "false")
         << ", \"stream_id\": " << stats_stream_id << ", \"published\": " << stats_published
         << ", \"write_failures\": " << stats_write_failures
         << ", \"publish_max_us\": " << static_cast<double>(stats_publish_max_ns) * 1e-3
         << "}, \"stop_signal\": " << stop_signal << "}\n";  // stop_signal stays last
    if (!json) {
      std::cerr << "ffteleop-netem: cannot write " << options.stats_json_path << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace
}  // namespace ffteleop::netem

int main(int argc, char** argv) {
  return ffteleop::live::program_main("ffteleop-netem", argc, argv, ffteleop::netem::run);
}
