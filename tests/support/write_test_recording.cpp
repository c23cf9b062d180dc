// write_test_recording PATH ROLE LOOP_MS [STALL_MS]: a recording as a live
// 1 kHz loop leaves it, without DDS, for the tests of stall_evidence and
// rerun_on_stall.sh. ROLE "slave" writes a slave step per tick, "master" a
// command sent per tick, for LOOP_MS ticks ending now. With STALL_MS, the loop
// stalls halfway: STALL_MS between two consecutive records, and a LOOP_OVERRUN
// event of the STALL_MS - 1 ticks missed, as PeriodicTimer reports them.
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "common/edge/record/recording_writer.hpp"

int main(int argc, char** argv) {
  using namespace ffteleop;
  if (argc < 4 || argc > 5) {
    std::cerr << "usage: write_test_recording PATH slave|master LOOP_MS [STALL_MS]\n";
    return 2;
  }
  const std::string path = argv[1];
  const std::string role = argv[2];
  const long loop_ms = std::atol(argv[3]);
  const long stall_ms = argc == 5 ? std::atol(argv[4]) : 0;
  if ((role != "slave" && role != "master") || loop_ms < 2 || stall_ms < 0 || stall_ms == 1) {
    std::cerr << "write_test_recording: bad arguments\n";
    return 2;
  }
  try {
    constexpr std::int64_t kPeriodNs = 1'000'000;
    RecordingHeader header = this_process_header();
    header.role = role;
    header.controller = role == "slave" ? "direct" : "";
    header.loop_period_ns = kPeriodNs;
    header.argv = {argv, argv + argc};
    header.command_line = path;
    const std::int64_t end_ns = realtime_now_ns();
    const std::int64_t start_ns = end_ns - (loop_ms + stall_ms) * kPeriodNs;
    header.start_realtime_ns = start_ns;
    RecordingWriterOptions sync;
    sync.synchronous = true;
    RecordingWriter writer(path, header, sync);
    writer.event(start_ns, EventKind::kStart);
    std::int64_t t = start_ns;
    for (long k = 0; k < loop_ms; ++k, t += kPeriodNs) {
      if (stall_ms > 0 && k == loop_ms / 2) {
        t += (stall_ms - 1) * kPeriodNs;  // this record comes STALL_MS after the last
        writer.event(t, EventKind::kLoopOverrun, static_cast<double>(stall_ms - 1));
      }
      if (role == "slave") {
        SlaveStepEntry step;
        step.stamp_ns = t;
        writer.slave_step(step);
      } else {
        ForceCommand command;
        command.seq = static_cast<std::uint64_t>(k + 1);
        command.stamp_ns = t;
        writer.command_sent(command, t);
      }
    }
    writer.close();
  } catch (const std::exception& e) {
    std::cerr << "write_test_recording: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
