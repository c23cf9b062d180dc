#include "lab/report/figures.hpp"

#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace ffteleop {

namespace {

std::string format_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string plot_script() {
  if (const char* env = std::getenv("FFTELEOP_PLOT_SCRIPT")) return env;
  return lab_script_path("plot_figures.py");
}

std::vector<std::string> output_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// Appends what is readable from fd to out; false at end of file or on an error.
bool drain(int fd, std::string& out) {
  char buf[4096];
  const ssize_t n = read(fd, buf, sizeof buf);
  if (n > 0) {
    out.append(buf, static_cast<std::size_t>(n));
    return true;
  }
  return n < 0 && errno == EINTR;
}

}  // namespace

std::string python_interpreter() {
  const char* python = std::getenv("FFTELEOP_PYTHON");
  return python != nullptr ? python : "/usr/bin/python3";
}

std::string lab_script_path(const std::string& name) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share/ffteleop" / name;
    if (std::filesystem::exists(installed)) return installed.string();
  }
  return FFTELEOP_SOURCE_DIR "/lab/scripts/" + name;
}

ProcessResult run_process(const std::vector<std::string>& argv, bool capture_stderr) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int out_fds[2];
  int err_fds[2] = {-1, -1};
  if (pipe(out_fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  if (capture_stderr && pipe(err_fds) != 0) {
    const int error = errno;
    close(out_fds[0]);
    close(out_fds[1]);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(error));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out_fds[0]);
  if (capture_stderr) {
    posix_spawn_file_actions_adddup2(&actions, err_fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, err_fds[0]);
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_fds[1]);
  if (capture_stderr) close(err_fds[1]);
  ProcessResult result;
  if (rc != 0) {
    close(out_fds[0]);
    if (capture_stderr) close(err_fds[0]);
    throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(rc));
  }
  // Both pipes at once: a child filling one while we block on the other would stall.
  pollfd fds[2] = {{out_fds[0], POLLIN, 0}, {err_fds[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.stdout_text, &result.stderr_text};
  int open_fds = capture_stderr ? 2 : 1;
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      if (!drain(fds[i].fd, *sinks[i])) {
        close(fds[i].fd);
        fds[i].fd = -1;  // poll skips negative descriptors
        --open_fds;
      }
    }
  }
  for (const pollfd& p : fds) {
    if (p.fd >= 0) close(p.fd);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::vector<std::string> plot_figures(const std::string& out_dir,
                                      const std::vector<LabeledTrace>& traces,
                                      const Scenario& scenario, const std::string& title_suffix) {
  std::vector<std::string> argv = {python_interpreter(), plot_script(), "--out", out_dir};
  if (!title_suffix.empty()) {
    argv.push_back("--title-suffix");
    argv.push_back(title_suffix);
  }
  for (const LabeledTrace& t : traces) {
    argv.push_back("--trace");
    argv.push_back(t.label + "=" + t.path);
  }
  const EnvironmentParams& env = scenario.environment;
  const std::pair<const char*, double> numbers[] = {
      {"--tissue-depth-m", env.tissue_depth_m},
      {"--tissue-k-base", env.tissue_stiffness_base_n_per_m},
      {"--tissue-k-quadratic", env.tissue_stiffness_quadratic_n_per_m},
      {"--tissue-damping", env.tissue_damping_n_s_per_m},
      {"--wall-position-m", env.wall_position_m},
      {"--wall-stiffness", env.wall_stiffness_n_per_m},
      {"--desired-velocity-mps", scenario.operator_model.desired_velocity_mps},
  };
  for (const auto& [flag, value] : numbers) {
    argv.push_back(flag);
    argv.push_back(format_number(value));
  }
  const ProcessResult result = run_process(argv);
  if (result.exit_status != 0) {
    throw std::runtime_error("plotting failed (" + argv[1] + ", exit " +
                             std::to_string(result.exit_status) + ")");
  }
  return output_lines(result.stdout_text);
}

std::vector<std::string> plot_delay_histograms(const std::string& out_dir,
                                               const std::vector<LabeledDelays>& runs,
                                               const std::string& title_suffix) {
  const std::string script = lab_script_path("plot_delays.py");
  std::vector<std::string> argv = {python_interpreter(), script, "--out", out_dir};
  if (!title_suffix.empty()) {
    argv.push_back("--title-suffix");
    argv.push_back(title_suffix);
  }
  for (const LabeledDelays& run : runs) {
    argv.push_back("--delays");
    argv.push_back(run.label + "=" + run.csv_path);
  }
  const ProcessResult result = run_process(argv, true);
  if (result.exit_status != 0) {
    const std::string message = trimmed(result.stderr_text);
    throw std::runtime_error("delay histograms failed (exit " + std::to_string(result.exit_status) +
                             "): " + (message.empty() ? script : message));
  }
  // Warnings of a successful run are still the user's to see.
  if (!result.stderr_text.empty()) std::cerr << result.stderr_text;
  return output_lines(result.stdout_text);
}

}  // namespace ffteleop
