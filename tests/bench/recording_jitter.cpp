// Period jitter of a slave recording's control steps (their CLOCK_REALTIME
// stamps), and round-trip statistics of a master recording. Usage:
//   recording_jitter slave.rec [master.rec]
#include <cstdio>
#include <iostream>
#include <unordered_map>

#include "common/edge/record/recording_reader.hpp"
#include "lab/analysis/recording_analysis.hpp"
#include "tests/bench/jitter_stats.hpp"

int main(int argc, char** argv) {
  using namespace ffteleop;
  if (argc < 2) {
    std::cerr << "usage: recording_jitter slave.rec [master.rec]\n";
    return 2;
  }
  try {
    const Recording slave = read_recording(argv[1]);
    std::vector<std::int64_t> wake_ns;
    for (const SlaveStepEntry& s : slave.slave_steps) wake_ns.push_back(s.stamp_ns);
    const std::int64_t period =
        slave.header.loop_period_ns > 0 ? slave.header.loop_period_ns : 1'000'000;
    bench::print_jitter("slave", wake_ns, period);
    if (argc > 2) {
      const Recording master = read_recording(argv[2]);
      const DelayStats rtt = delay_stats(round_trip_ms(master));
      std::printf("echo_rtt count=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f\n", rtt.count,
                  rtt.p50_ms * 1e3, rtt.p99_ms * 1e3, rtt.max_ms * 1e3);
      // The echo includes up to a period waiting in each loop; the transport
      // round trip of the same exchange is its two one-way legs: the command's
      // (slave reception − send stamp) plus the echoing state's. The sample's
      // own stamp is taken at the top of the sender's tick, so these legs
      // also hold the sender's work before write(); wire_rtt starts each leg
      // at Fast DDS's source timestamp (taken in write()) instead, the part a
      // bare ping-pong measures. tick_to_write is the rest: stamp -> write().
      struct Leg {
        double stamp_ms;
        double wire_ms;
      };
      std::unordered_map<std::uint64_t, Leg> forward_ms;
      for (const ReceivedCommandEntry& c : slave.commands_received) {
        forward_ms[c.command.seq] = {
            static_cast<double>(c.reception_stamp_ns - c.command.stamp_ns) * 1e-6,
            c.source_stamp_ns > 0
                ? static_cast<double>(c.reception_stamp_ns - c.source_stamp_ns) * 1e-6
                : -1.0};
      }
      std::vector<double> transport_ms;
      std::vector<double> wire_ms;
      std::vector<double> tick_to_write_ms;
      for (const ReceivedStateEntry& s : master.states_received) {
        const auto it = forward_ms.find(s.state.command_seq);
        if (it == forward_ms.end()) continue;
        const double back_stamp =
            static_cast<double>(s.reception_stamp_ns - s.state.stamp_ns) * 1e-6;
        transport_ms.push_back(it->second.stamp_ms + back_stamp);
        if (it->second.wire_ms >= 0 && s.source_stamp_ns > 0) {
          const double back_wire =
              static_cast<double>(s.reception_stamp_ns - s.source_stamp_ns) * 1e-6;
          wire_ms.push_back(it->second.wire_ms + back_wire);
          tick_to_write_ms.push_back(it->second.stamp_ms - it->second.wire_ms + back_stamp -
                                     back_wire);
        }
      }
      const DelayStats forward = delay_stats(forward_delays_ms(slave));
      const DelayStats backward = delay_stats(backward_delays_ms(master));
      std::printf("forward count=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f\n", forward.count,
                  forward.p50_ms * 1e3, forward.p99_ms * 1e3, forward.max_ms * 1e3);
      std::printf("backward count=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f\n", backward.count,
                  backward.p50_ms * 1e3, backward.p99_ms * 1e3, backward.max_ms * 1e3);
      const DelayStats t = delay_stats(transport_ms);
      std::printf("transport_rtt count=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f\n", t.count,
                  t.p50_ms * 1e3, t.p99_ms * 1e3, t.max_ms * 1e3);
      const DelayStats w = delay_stats(wire_ms);
      std::printf("wire_rtt count=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f\n", w.count,
                  w.p50_ms * 1e3, w.p99_ms * 1e3, w.max_ms * 1e3);
      const DelayStats tw = delay_stats(tick_to_write_ms);
      std::printf("tick_to_write count=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f\n", tw.count,
                  tw.p50_ms * 1e3, tw.p99_ms * 1e3, tw.max_ms * 1e3);
    }
  } catch (const std::exception& e) {
    std::cerr << "recording_jitter: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
