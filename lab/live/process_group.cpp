#include "lab/live/process_group.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/process.hpp>
#include <boost/process/extend.hpp>
#include <fstream>
#include <functional>
#include <set>
#include <stdexcept>

namespace ffteleop {

namespace bp = boost::process;

struct ProcessGroup::Child {
  ChildSpec spec;
  bp::child process;
  std::optional<int> exit_code;
  pid_t pgid = -1;  // the process group it runs in
};

struct ProcessGroup::Signals {
  explicit Signals(boost::asio::io_context& io) : set(io, SIGINT, SIGTERM) {}
  boost::asio::signal_set set;
  bool received = false;
};

namespace {

std::string last_line_of(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

}  // namespace

ProcessGroup::ProcessGroup() : signals_(std::make_unique<Signals>(io_)) {
  signals_->set.async_wait([this](const boost::system::error_code& ec, int) {
    if (!ec) signals_->received = true;
  });
}

ProcessGroup::~ProcessGroup() {
  try {
    stop_all(std::chrono::milliseconds(2000));
  } catch (...) {
    // Destructors must not throw; stop_all already killed what it could.
  }
}

void ProcessGroup::start(const ChildSpec& spec) {
  auto child = std::make_unique<Child>();
  child->spec = spec;
  Child* raw = child.get();
  // The group of the children still running (a group lasts while a member is
  // unreaped), else a new one led by this child.
  const pid_t join = process_group() > 0 ? static_cast<pid_t>(pgid_) : 0;
  const pid_t parent = ::getpid();
  // In the child, between fork and exec: only async-signal-safe calls.
  const auto setup = [join, parent](auto&) {
    if (::setpgid(0, join) != 0 && join != 0) ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    // The parent died before the death signal was set: nobody would send it.
    if (::getppid() != parent) ::_exit(128 + SIGTERM);
  };
  try {
    child->process = bp::child(
        bp::exe = spec.executable, bp::args = spec.args,
        (bp::std_out & bp::std_err) > spec.log_path, bp::std_in < bp::null, io_,
        bp::extend::on_exec_setup = setup,
        bp::on_exit = [raw](int exit, const std::error_code&) { raw->exit_code = exit; });
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot start " + spec.name + " (" + spec.executable +
                             "): " + e.what());
  }
  // bp::child returns once the child has exec'd: its setpgid is done. It is
  // not reaped before io_ runs, so getpgid() cannot reach another process.
  raw->pgid = ::getpgid(raw->process.id());
  if (raw->pgid > 0 && raw->pgid != ::getpgrp()) pgid_ = raw->pgid;
  children_.push_back(std::move(child));
}

int ProcessGroup::process_group() const {
  for (const auto& c : children_) {
    if (!c->exit_code && c->pgid == pgid_) return pgid_;
  }
  return -1;
}

void ProcessGroup::poll_until(std::chrono::steady_clock::time_point deadline,
                              const std::function<bool()>& done, bool stop_on_signal) {
  while (!done() && !(stop_on_signal && signals_->received) &&
         std::chrono::steady_clock::now() < deadline) {
    io_.restart();
    io_.run_for(std::chrono::milliseconds(20));
  }
}

std::optional<ChildExit> ProcessGroup::wait_any(std::chrono::milliseconds timeout) {
  Child* culprit = nullptr;
  const auto any_exited = [&] {
    for (auto& c : children_) {
      if (c->exit_code) {
        culprit = c.get();
        return true;
      }
    }
    return false;
  };
  poll_until(std::chrono::steady_clock::now() + timeout, any_exited, true);
  if (culprit == nullptr) return std::nullopt;
  return ChildExit{culprit->spec.name, *culprit->exit_code, last_line_of(culprit->spec.log_path)};
}

std::vector<ChildExit> ProcessGroup::stop_all(std::chrono::milliseconds grace) {
  // One SIGTERM per process group of unreaped children (whatever they started
  // themselves too); a child that is not in a group of its own, by itself.
  std::set<pid_t> groups;
  for (auto& c : children_) {
    if (!c->exit_code && c->process.valid() && c->process.running()) {
      if (c->pgid > 0 && c->pgid != ::getpgrp()) {
        groups.insert(c->pgid);
      } else {
        ::kill(c->process.id(), SIGTERM);
      }
    }
  }
  for (const pid_t g : groups) ::kill(-g, SIGTERM);
  auto all_exited = [this] {
    for (auto& c : children_) {
      if (!c->exit_code) return false;
    }
    return true;
  };
  // The whole grace period even after a stop signal (a Ctrl-C is why most
  // stops happen): a child killed while it closes its recording loses its end.
  poll_until(std::chrono::steady_clock::now() + grace, all_exited, false);
  for (auto& c : children_) {
    if (!c->exit_code) {
      std::error_code ec;
      c->process.terminate(ec);  // SIGKILL
      c->process.wait(ec);
      if (!c->exit_code) c->exit_code = 128 + SIGKILL;
    }
  }
  std::vector<ChildExit> exits;
  for (auto& c : children_) {
    exits.push_back({c->spec.name, *c->exit_code, last_line_of(c->spec.log_path)});
  }
  children_.clear();
  return exits;
}

bool ProcessGroup::interrupted() const { return signals_->received; }

int ProcessGroup::pid_of(const std::string& name) const {
  for (const auto& c : children_) {
    if (c->spec.name == name) return c->process.id();
  }
  return -1;
}

}  // namespace ffteleop
