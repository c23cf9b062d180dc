// The frame every live program shares (docs/realtime.md): main()'s exit
// codes, the stop signals, the participant and the recording, one-line
// notices off the loop thread, and the periodic loop itself.
//
// The order is the point. Everything that starts a thread (the DDS
// participant and its endpoints, the recording writer, the notice queue) is
// made first, on an ordinary thread; then run_loop() (or enter_realtime())
// raises the calling thread alone to SCHED_FIFO and pins it. Threads made
// before keep SCHED_OTHER and every CPU, so Fast DDS's receive and event
// threads never share the loop's CPU at the loop's priority. mlockall, with
// --rt, is process-wide, as it must be.
//
//   int run(int argc, char** argv) {
//     Options options; if (!options.parse(argc, argv)) return 0;
//     live::LoopProgram program("ffteleop-slave", options.live.rt);
//     dds::Participant participant = program.participant(options.live);
//     RecordingWriter recording = program.recording(options.live, header);
//     ...
//     program.run_loop(period_ns, [&](const live::Tick& tick) { ...; return true; });
//   }
//   int main(int argc, char** argv) {
//     return live::program_main("ffteleop-slave", argc, argv, run);
//   }
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "common/edge/cli/program_options.hpp"
#include "common/edge/dds/participant.hpp"
#include "common/edge/live/notice_queue.hpp"
#include "common/edge/record/recording_writer.hpp"
#include "common/edge/rt/realtime.hpp"

namespace ffteleop::live {

// Calls run(argc, argv) and turns what escapes it into an exit status, with
// "<program>: <message>" on stderr: a command-line error
// (boost::program_options::error) or a ConfigError exits 2, any other
// std::exception 1.
int program_main(const char* program, int argc, char** argv, int (*run)(int, char**));

// One tick of run_loop().
struct Tick {
  std::int64_t index = 0;         // 0, 1, 2, ... (the ticks run so far)
  int missed = 0;                 // ticks missed before this one (PeriodicTimer::wait())
  std::int64_t scheduled_ns = 0;  // CLOCK_MONOTONIC instant this tick was due
};

struct LoopStats {
  std::int64_t ticks = 0;         // ticks run
  std::int64_t missed_ticks = 0;  // sum of Tick::missed
  std::int64_t late_ticks = 0;    // ticks with missed > 0
};

class LoopProgram {
 public:
  // Installs the SIGINT/SIGTERM stop flag and starts the notice queue's
  // thread (so before anything is real-time). With --rt (and a
  // --rt-dds-priority other than 0), the calling thread then takes the DDS
  // threads' SCHED_FIFO priority (no pin), so that the DDS threads made next
  // inherit it; the recorder and the notice thread reset themselves to
  // normal scheduling.
  LoopProgram(std::string program, const rt::RtOptions& rt);
  ~LoopProgram();
  LoopProgram(const LoopProgram&) = delete;
  LoopProgram& operator=(const LoopProgram&) = delete;

  const std::string& name() const { return name_; }
  NoticeQueue& notices() { return notices_; }

  // The live options' participant, named after the program (or `name`).
  dds::Participant participant(const LiveOptions& live, const std::string& name = "") const;
  // The live options' recording (--record, --overwrite).
  RecordingWriter recording(const LiveOptions& live, const RecordingHeader& header) const;

  // Makes the CALLING thread the real-time one: apply_rt_options() (pin and
  // SCHED_FIFO for this thread, mlockall for the process). Warnings go to
  // stderr as "<program>: warning: ...". Call it once every other thread
  // exists; run_loop() does. Later calls do nothing.
  void enter_realtime();

  // Runs tick(const Tick&) -> bool every period_ns on an absolute-time timer
  // (rt::PeriodicTimer) until it returns false, `max_ticks` ticks have run
  // (negative: no limit; 0: none) or a stop signal came; a signal during the
  // sleep still lets the tick due run, as the loops always did. Enters real
  // time first (if enter_realtime() was not called already).
  template <typename TickFn>
  LoopStats run_loop(std::int64_t period_ns, TickFn&& tick) {
    return run_loop(period_ns, -1, std::forward<TickFn>(tick));
  }
  template <typename TickFn>
  LoopStats run_loop(std::int64_t period_ns, std::int64_t max_ticks, TickFn&& tick) {
    enter_realtime();
    LoopStats stats;
    rt::PeriodicTimer timer(period_ns);
    while (!rt::stop_requested() && (max_ticks < 0 || stats.ticks < max_ticks)) {
      Tick t;
      t.missed = timer.wait();
      t.index = stats.ticks;
      t.scheduled_ns = timer.tick_ns();
      stats.missed_ticks += t.missed;
      if (t.missed > 0) ++stats.late_ticks;
      ++stats.ticks;
      if (!tick(static_cast<const Tick&>(t))) break;
    }
    loop_stats_ = stats;
    return stats;
  }

  const LoopStats& loop_stats() const { return loop_stats_; }

 private:
  std::string name_;
  rt::RtOptions rt_;
  bool realtime_ = false;
  NoticeQueue notices_;
  LoopStats loop_stats_;
};

}  // namespace ffteleop::live
