// A would-be operator for the DDS Security tests: joins a domain with or
// without security and, for --seconds, publishes valid commands at 1 kHz on
// ffteleop/command and takes what arrives on ffteleop/state. Prints one line:
//   writer=ok|refused reader=ok|refused matched=0|1 commands_sent=N states_received=M
// "refused": Fast DDS's access control would not let it create the endpoint.
// With --view 1 it also reads what a viewer reads, ffteleop/command and
// ffteleop/netem_stats, and appends to that line
//   command_reader=ok|refused commands_received=K stats_reader=ok|refused netem_stats_received=L
//
//   dds_access_peer --domain N --seconds S [--secure DIR --identity NAME] [--view 1]
//
// Exit status: 0 (whatever was refused), 2 on bad arguments, 4 when the
// participant itself cannot be created.
#include <time.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"

namespace {

std::int64_t realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ffteleop;
  dds::ParticipantOptions options;
  options.domain_id = -1;
  options.name = "ffteleop-access-peer";
  long seconds = -1;
  bool view = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--domain") {
      options.domain_id = std::atoi(value.c_str());
    } else if (flag == "--seconds") {
      seconds = std::atol(value.c_str());
    } else if (flag == "--secure") {
      options.network.secure_dir = value;
    } else if (flag == "--identity") {
      options.network.identity = value;
    } else if (flag == "--view") {
      view = value == "1";
    } else {
      seconds = -1;
      break;
    }
  }
  if (options.domain_id < 0 || seconds < 0 || argc % 2 == 0) {
    std::fprintf(stderr,
                 "usage: dds_access_peer --domain N --seconds S [--secure DIR --identity NAME] "
                 "[--view 1]\n");
    return 2;
  }
  std::unique_ptr<dds::Participant> participant;
  try {
    participant = std::make_unique<dds::Participant>(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_access_peer: %s\n", e.what());
    return 4;
  }
  std::unique_ptr<dds::CommandWriter> writer;
  std::unique_ptr<dds::StateReader> reader;
  try {
    writer = std::make_unique<dds::CommandWriter>(*participant);
  } catch (const dds::DdsError&) {
  }
  try {
    reader = std::make_unique<dds::StateReader>(*participant);
  } catch (const dds::DdsError&) {
  }
  std::unique_ptr<dds::CommandReader> command_reader;
  std::unique_ptr<dds::NetemStatsReader> stats_reader;
  if (view) {
    try {
      command_reader = std::make_unique<dds::CommandReader>(*participant);
    } catch (const dds::DdsError&) {
    }
    try {
      stats_reader = std::make_unique<dds::NetemStatsReader>(*participant);
    } catch (const dds::DdsError&) {
    }
  }
  long sent = 0, received = 0, commands_received = 0, stats_received = 0;
  bool matched = false;
  std::array<dds::Received<SlaveState>, 64> batch;
  std::array<dds::Received<ForceCommand>, 64> command_batch;
  std::array<dds::Received<dds::NetemStatsSample>, 8> stats_batch;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (long k = 1; k <= seconds * 1000; ++k) {
    if (writer) {
      ForceCommand c;
      c.seq = static_cast<std::uint64_t>(k);
      c.stamp_ns = realtime_ns();
      c.force_n = 0.002;  // a valid, small command
      if (writer->write(c)) ++sent;
      matched = matched || writer->status().matched > 0;
    }
    if (reader) {
      received += static_cast<long>(reader->take(batch));
      matched = matched || reader->status().matched > 0;
    }
    if (command_reader) commands_received += static_cast<long>(command_reader->take(command_batch));
    if (stats_reader) stats_received += static_cast<long>(stats_reader->take(stats_batch));
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  std::printf("writer=%s reader=%s matched=%d commands_sent=%ld states_received=%ld",
              writer ? "ok" : "refused", reader ? "ok" : "refused", matched ? 1 : 0, sent,
              received);
  if (view) {
    std::printf(" command_reader=%s commands_received=%ld stats_reader=%s netem_stats_received=%ld",
                command_reader ? "ok" : "refused", commands_received,
                stats_reader ? "ok" : "refused", stats_received);
  }
  std::printf("\n");
  return 0;
}
