// Bare Fast DDS ping-pong: the round-trip floor that the master -> slave ->
// master transport is compared with (tests/bench/live_bench.sh,
// docs/realtime.md). Same IDL types, topics and transport (the loopback
// participant profile: UDPv4 on 127.0.0.1 only), nothing else: no ffteleop
// core, no polling loop (each side answers from Fast DDS's data callback).
//
//   dds_pingpong --role pong [--domain 0] [--count 5000]   # start first
//   dds_pingpong --role ping [--domain 0] [--count 5000] [--rate-hz 1000] [--warmup 100]
//
// ping writes a ForceCommand at --rate-hz; pong answers each with a SlaveState
// echoing command_seq; ping prints the round trip (CLOCK_MONOTONIC) p50, p99
// and max in microseconds over the samples after the warm-up, and the losses.
// --profiles FILE overrides the profile file (default: as ffteleop::dds).
//
// --qos bare (default): the endpoints' QoS set in code to what the live
//   topics need and no more: BEST_EFFORT, KEEP_LAST 1, VOLATILE, synchronous
//   publication, data sharing off (so UDP, like the live streams); no deadline,
//   no liveliness lease, no listener but data_available.
// --qos profiles: the ffteleop endpoint profiles (deadline 10 ms, liveliness
//   50 ms / 12.5 ms), as the live programs use them.
// --rt, --rt-priority N, --cpu N: as the live programs' options, applied per
//   --rt-scope: `thread` (default, what the live programs do since the loop
//   scaffold) raises and pins only the main (writing) thread once the
//   participant exists, so Fast DDS's threads stay SCHED_OTHER on every CPU;
//   `process` applies them before the participant is made, so every Fast DDS
//   thread inherits SCHED_FIFO and the pin (what the live programs did before);
//   `split` makes Fast DDS's threads SCHED_FIFO at --dds-priority (default
//   the loop's minus 10) on every CPU, then the main thread alone gets the
//   loop's priority and the pin (the live programs with --rt-dds-priority).
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/edge/dds/participant.hpp"  // default_profiles_file() only
#include "common/edge/rt/realtime.hpp"      // the live programs' RT options
#include "idl/dds/ffteleopPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using namespace std::chrono_literals;

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "dds_pingpong: %s\n", what.c_str());
  std::exit(1);
}

struct Options {
  std::string role;
  int domain = 0;
  long count = 5000;
  long rate_hz = 1000;
  long warmup = 100;
  std::string profiles;
  std::string qos = "bare";
  std::string rt_scope = "thread";
  int dds_priority = -1;  // split: -1 = the loop's priority - 10
  ffteleop::rt::RtOptions rt;
};

Options parse(int argc, char** argv) {
  Options o;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--rt") {
      o.rt.enabled = true;
    } else {
      args.emplace_back(argv[i]);
    }
  }
  for (std::size_t i = 0; i + 1 < args.size(); i += 2) {
    const std::string& flag = args[i];
    const std::string& value = args[i + 1];
    if (flag == "--qos") {
      o.qos = value;
    } else if (flag == "--rt-scope") {
      o.rt_scope = value;
    } else if (flag == "--dds-priority") {
      o.dds_priority = std::atoi(value.c_str());
    } else if (flag == "--rt-priority") {
      o.rt.priority = std::atoi(value.c_str());
    } else if (flag == "--cpu") {
      o.rt.cpu = std::atoi(value.c_str());
    } else if (flag == "--role") {
      o.role = value;
    } else if (flag == "--domain") {
      o.domain = std::atoi(value.c_str());
    } else if (flag == "--count") {
      o.count = std::atol(value.c_str());
    } else if (flag == "--rate-hz") {
      o.rate_hz = std::atol(value.c_str());
    } else if (flag == "--warmup") {
      o.warmup = std::atol(value.c_str());
    } else if (flag == "--profiles") {
      o.profiles = value;
    } else {
      fail("unknown option " + flag);
    }
  }
  if ((o.role != "ping" && o.role != "pong") || args.size() % 2 != 0 || o.count <= 0 ||
      o.rate_hz <= 0 || o.warmup < 0 || o.warmup >= o.count ||
      (o.qos != "bare" && o.qos != "profiles") ||
      (o.rt_scope != "thread" && o.rt_scope != "process" && o.rt_scope != "split")) {
    fail(
        "usage: dds_pingpong --role ping|pong [--domain N] [--count N] [--rate-hz HZ] "
        "[--warmup N] [--profiles FILE] [--qos bare|profiles] [--rt] [--rt-priority N] "
        "[--cpu N] [--rt-scope thread|process|split] [--dds-priority N]");
  }
  if (o.profiles.empty()) o.profiles = ffteleop::dds::default_profiles_file();
  return o;
}

void apply_rt(const Options& o) {
  for (const std::string& w : ffteleop::rt::apply_rt_options(o.rt)) {
    std::fprintf(stderr, "dds_pingpong: warning: %s\n", w.c_str());
  }
}

// Before the participant: what Fast DDS's threads inherit.
void apply_rt_before(const Options& o) {
  if (o.rt_scope == "process") {
    apply_rt(o);
  } else if (o.rt_scope == "split" && o.rt.enabled) {
    ffteleop::rt::RtOptions dds = o.rt;
    dds.cpu = -1;
    dds.priority = o.dds_priority >= 0 ? o.dds_priority : std::max(1, o.rt.priority - 10);
    for (const std::string& w : ffteleop::rt::apply_rt_options(dds)) {
      std::fprintf(stderr, "dds_pingpong: warning: %s\n", w.c_str());
    }
  }
}

// The live topics' QoS and nothing more (see --qos bare above).
fdds::DataWriterQos bare_writer_qos(fdds::Publisher* publisher) {
  fdds::DataWriterQos qos = publisher->get_default_datawriter_qos();
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  qos.data_sharing().off();
  return qos;
}
fdds::DataReaderQos bare_reader_qos(fdds::Subscriber* subscriber) {
  fdds::DataReaderQos qos = subscriber->get_default_datareader_qos();
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.data_sharing().off();
  return qos;
}

// The participant (the loopback profile: the live programs' transport), both
// topics, one writer and one reader, with the QoS --qos asks for.
class Node {
 public:
  Node(const Options& o, fdds::DataReaderListener* listener) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(o.profiles) != ReturnCode_t::RETCODE_OK) {
      fail("cannot load " + o.profiles);
    }
    participant_ =
        factory->create_participant_with_profile(o.domain, "ffteleop_participant_loopback");
    if (participant_ == nullptr) fail("cannot create the participant");
    fdds::TypeSupport command_type(new ffteleop::msg::ForceCommandPubSubType());
    fdds::TypeSupport state_type(new ffteleop::msg::SlaveStatePubSubType());
    command_type.register_type(participant_);
    state_type.register_type(participant_);
    auto* command_topic = participant_->create_topic(
        "ffteleop/command", command_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* state_topic = participant_->create_topic("ffteleop/state", state_type.get_type_name(),
                                                   fdds::TOPIC_QOS_DEFAULT);
    auto* publisher = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto* subscriber = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    const bool ping = o.role == "ping";
    if (o.qos == "bare") {
      writer_ = publisher->create_datawriter(ping ? command_topic : state_topic,
                                             bare_writer_qos(publisher), nullptr,
                                             fdds::StatusMask::none());
      reader_ = subscriber->create_datareader(ping ? state_topic : command_topic,
                                              bare_reader_qos(subscriber), listener,
                                              fdds::StatusMask::data_available());
    } else {
      writer_ = publisher->create_datawriter_with_profile(
          ping ? command_topic : state_topic,
          ping ? "ffteleop_command_writer" : "ffteleop_state_writer");
      reader_ = subscriber->create_datareader_with_profile(
          ping ? state_topic : command_topic,
          ping ? "ffteleop_state_reader" : "ffteleop_command_reader", listener,
          fdds::StatusMask::data_available());
    }
    if (writer_ == nullptr || reader_ == nullptr) fail("cannot create the writer or reader");
  }
  ~Node() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  fdds::DataWriter* writer() const { return writer_; }

  // Both directions matched (for ping: the pong's writer and reader).
  bool wait_matched(std::chrono::seconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    fdds::PublicationMatchedStatus pub;
    fdds::SubscriptionMatchedStatus sub;
    while (std::chrono::steady_clock::now() < end) {
      writer_->get_publication_matched_status(pub);
      reader_->get_subscription_matched_status(sub);
      if (pub.current_count > 0 && sub.current_count > 0) return true;
      std::this_thread::sleep_for(1ms);
    }
    return false;
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

// pong: answer every command at once, from Fast DDS's receive thread.
class PongListener : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&command_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      state_.seq(command_.seq());
      state_.command_seq(command_.seq());
      state_.command_stamp_ns(command_.stamp_ns());
      writer->write(&state_);
      received.fetch_add(1, std::memory_order_relaxed);
    }
  }
  fdds::DataWriter* writer = nullptr;
  std::atomic<long> received{0};

 private:
  ffteleop::msg::ForceCommand command_;
  ffteleop::msg::SlaveState state_;
};

// ping: the round trip of each echoed command, by seq.
class PingListener : public fdds::DataReaderListener {
 public:
  explicit PingListener(long count)
      : sent_ns(static_cast<std::size_t>(count) + 1), rtt_ns(static_cast<std::size_t>(count) + 1) {}
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&state_, &info) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t now = monotonic_ns();
      const std::uint64_t seq = state_.command_seq();
      if (!info.valid_data || seq == 0 || seq >= sent_ns.size()) continue;
      rtt_ns[seq].store(now - sent_ns[seq].load(std::memory_order_acquire),
                        std::memory_order_relaxed);
    }
  }
  std::vector<std::atomic<std::int64_t>> sent_ns;
  std::vector<std::atomic<std::int64_t>> rtt_ns;  // 0: no answer

 private:
  ffteleop::msg::SlaveState state_;
};

int run_pong(const Options& o) {
  PongListener listener;
  apply_rt_before(o);
  Node node(o, &listener);
  listener.writer = node.writer();
  if (o.rt_scope != "process") apply_rt(o);
  std::printf("pong: domain %d, profiles %s, qos %s, waiting for ping\n", o.domain,
              o.profiles.c_str(), o.qos.c_str());
  std::fflush(stdout);
  // Until --count commands, or 3 s without a new one once they started, or
  // 60 s without any.
  long last = 0;
  auto last_change = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(10ms);
    const long now_received = listener.received.load(std::memory_order_relaxed);
    if (now_received >= o.count) break;
    if (now_received != last) {
      last = now_received;
      last_change = std::chrono::steady_clock::now();
    }
    const auto idle = std::chrono::steady_clock::now() - last_change;
    if ((last > 0 && idle > 3s) || idle > 60s) break;
  }
  std::printf("pong: answered %ld commands\n", listener.received.load());
  return 0;
}

int run_ping(const Options& o) {
  PingListener listener(o.count);
  apply_rt_before(o);
  Node node(o, &listener);
  if (o.rt_scope != "process") apply_rt(o);
  const std::int64_t t0 = monotonic_ns();
  if (!node.wait_matched(30s)) fail("no pong matched within 30 s (start the pong first)");
  std::printf("ping: matched in %.1f ms; %ld round trips at %ld Hz\n",
              static_cast<double>(monotonic_ns() - t0) / 1e6, o.count, o.rate_hz);
  // Both directions are matched at our end; give the pong's side of discovery
  // a moment so the first commands are not lost to it (warm-up covers the rest).
  std::this_thread::sleep_for(100ms);

  ffteleop::msg::ForceCommand command;
  const long period_ns = 1'000'000'000L / o.rate_hz;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long k = 1; k <= o.count; ++k) {
    const auto seq = static_cast<std::uint64_t>(k);
    command.seq(seq);
    const std::int64_t sent = monotonic_ns();
    command.stamp_ns(sent);
    listener.sent_ns[seq].store(sent, std::memory_order_release);
    node.writer()->write(&command);
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  std::this_thread::sleep_for(100ms);  // the last answers

  std::vector<double> us;
  for (long k = o.warmup + 1; k <= o.count; ++k) {
    const std::int64_t rtt = listener.rtt_ns[static_cast<std::size_t>(k)].load();
    if (rtt > 0) us.push_back(static_cast<double>(rtt) / 1e3);
  }
  const long measured = o.count - o.warmup;
  if (us.empty()) fail("no answers");
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return us[std::min(us.size() - 1,
                       static_cast<std::size_t>(q * static_cast<double>(us.size())))];
  };
  std::printf(
      "rtt_us p50 %.1f p99 %.1f max %.1f (answered %zu of %ld after %ld warm-up, lost %ld)\n",
      at(0.50), at(0.99), us.back(), us.size(), measured, o.warmup,
      measured - static_cast<long>(us.size()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  return o.role == "ping" ? run_ping(o) : run_pong(o);
}
