// Child-process supervision for `ffteleop run` on Boost.Asio: start programs
// with their output in log files, learn at once when one exits, stop them with
// SIGTERM then SIGKILL, and forward our own SIGINT/SIGTERM. Every child is
// reaped before the group is destroyed.
//
// The children never outlive this process. Each gets PR_SET_PDEATHSIG
// (SIGTERM), set between fork and exec and checked against a parent that died
// before it was set, so a kill -9 of `ffteleop run` stops them cleanly too.
// They run in a process group of their own (one for all the children running
// at a time), signalled as one by stop_all(). So a Ctrl-C in a terminal
// reaches only `ffteleop run`, which stops them in order: SIGTERM to the
// group, SIGKILL after the grace period. The death signal follows the thread
// that started a child: call start() from a thread that lives as long as the
// group (the main thread).
#pragma once

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ffteleop {

struct ChildSpec {
  std::string name;  // e.g. "slave"
  std::string executable;
  std::vector<std::string> args;
  std::string log_path;  // stdout and stderr
};

struct ChildExit {
  std::string name;
  int exit_code = 0;      // 128 + signal when killed
  std::string last_line;  // the last line the child wrote to its log
};

class ProcessGroup {
 public:
  ProcessGroup();
  ~ProcessGroup();  // kills and reaps whatever still runs

  void start(const ChildSpec& spec);  // throws std::runtime_error if it cannot start
  // Runs until a child exits (returned), a stop signal arrives or the timeout
  // passes (both nullopt; see interrupted()).
  std::optional<ChildExit> wait_any(std::chrono::milliseconds timeout);
  // SIGTERM to every running child, SIGKILL after `grace`; reaps all; returns their exits.
  std::vector<ChildExit> stop_all(std::chrono::milliseconds grace);
  bool interrupted() const;  // a SIGINT/SIGTERM reached `ffteleop run`
  int pid_of(const std::string& name) const;
  // The process group of the running children (not ours), or -1 when none runs.
  int process_group() const;

 private:
  struct Child;
  // Runs io_ until done(), the deadline or (when `stop_on_signal`) a stop signal.
  void poll_until(std::chrono::steady_clock::time_point deadline, const std::function<bool()>& done,
                  bool stop_on_signal);
  boost::asio::io_context io_;
  std::vector<std::unique_ptr<Child>> children_;
  int pgid_ = -1;  // the children's process group, while one of its members is unreaped
  struct Signals;
  std::unique_ptr<Signals> signals_;
};

}  // namespace ffteleop
