#include "lab/process_group.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/process.hpp>
#include <fstream>
#include <functional>
#include <stdexcept>

namespace ffteleop {

namespace bp = boost::process;

struct ProcessGroup::Child {
  ChildSpec spec;
  bp::child process;
  std::optional<int> exit_code;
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
  try {
    child->process = bp::child(
        bp::exe = spec.executable, bp::args = spec.args,
        (bp::std_out & bp::std_err) > spec.log_path, bp::std_in < bp::null, io_,
        bp::on_exit = [raw](int exit, const std::error_code&) { raw->exit_code = exit; });
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot start " + spec.name + " (" + spec.executable +
                             "): " + e.what());
  }
  children_.push_back(std::move(child));
}

void ProcessGroup::poll_until(std::chrono::steady_clock::time_point deadline,
                              const std::function<bool()>& done) {
  while (!done() && !signals_->received && std::chrono::steady_clock::now() < deadline) {
    io_.restart();
    io_.run_for(std::chrono::milliseconds(20));
  }
}

std::optional<ChildExit> ProcessGroup::wait_any(std::chrono::milliseconds timeout) {
  Child* culprit = nullptr;
  poll_until(std::chrono::steady_clock::now() + timeout, [&] {
    for (auto& c : children_) {
      if (c->exit_code) {
        culprit = c.get();
        return true;
      }
    }
    return false;
  });
  if (culprit == nullptr) return std::nullopt;
  return ChildExit{culprit->spec.name, *culprit->exit_code, last_line_of(culprit->spec.log_path)};
}

std::vector<ChildExit> ProcessGroup::stop_all(std::chrono::milliseconds grace) {
  for (auto& c : children_) {
    if (!c->exit_code && c->process.valid() && c->process.running()) {
      ::kill(c->process.id(), SIGTERM);
    }
  }
  auto all_exited = [this] {
    for (auto& c : children_) {
      if (!c->exit_code) return false;
    }
    return true;
  };
  poll_until(std::chrono::steady_clock::now() + grace, all_exited);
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
