// The other process of dds_test's two-process tests: writes both streams with
// the test pattern (test_samples.hpp) at 1 kHz for --stream-ms samples, prints
// "streamed", then stays alive without writing (so the reader sees deadline
// misses but a live writer) until killed or --lifetime-s passes.
//
//   dds_test_peer --domain N --stream-ms MS [--lifetime-s S]
//
// Exit status: 0 after the lifetime, 2 on bad arguments, 3 if no reader
// matched within 30 s, 4 on a DDS error.
#include <time.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "common/edge/dds/endpoints.hpp"
#include "common/edge/dds/participant.hpp"
#include "tests/dds/test_samples.hpp"

namespace {

void sleep_until(timespec& next, long step_ns) {
  next.tv_nsec += step_ns;
  while (next.tv_nsec >= 1'000'000'000) {
    next.tv_nsec -= 1'000'000'000;
    ++next.tv_sec;
  }
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1;
  long stream_ms = -1;
  long lifetime_s = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const long value = std::strtol(argv[i + 1], nullptr, 10);
    if (flag == "--domain") {
      domain = static_cast<int>(value);
    } else if (flag == "--stream-ms") {
      stream_ms = value;
    } else if (flag == "--lifetime-s") {
      lifetime_s = value;
    } else {
      domain = -1;
      break;
    }
  }
  if (domain < 0 || stream_ms < 0 || argc % 2 == 0) {
    std::fprintf(stderr, "usage: dds_test_peer --domain N --stream-ms MS [--lifetime-s S]\n");
    return 2;
  }

  try {
    using namespace ffteleop::dds;
    ParticipantOptions options;
    options.domain_id = domain;
    options.name = "ffteleop-test-peer";
    Participant participant(options);
    CommandWriter commands(participant);
    StateWriter states(participant);
    if (!commands.wait_for_match(std::chrono::seconds(30)) ||
        !states.wait_for_match(std::chrono::seconds(30))) {
      std::fprintf(stderr, "dds_test_peer: no reader matched within 30 s\n");
      return 3;
    }
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (long k = 1; k <= stream_ms; ++k) {
      const auto seq = static_cast<std::uint64_t>(k);
      commands.write(testing::command_for(seq));
      states.write(testing::state_for(seq));
      sleep_until(next, 1'000'000);
    }
    std::printf("streamed\n");
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::seconds(lifetime_s));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_test_peer: %s\n", e.what());
    return 4;
  }
  return 0;
}
