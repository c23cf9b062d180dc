#include "lab/figures.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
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

// The plotter ships next to the binary once installed, in the source tree when built.
std::string plot_script_path() {
  if (const char* env = std::getenv("FFTELEOP_PLOT_SCRIPT")) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share/ffteleop/plot_figures.py";
    if (std::filesystem::exists(installed)) return installed.string();
  }
  return FFTELEOP_SOURCE_DIR "/lab/plot_figures.py";
}

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  ProcessResult result;
  if (rc != 0) {
    close(pipe_fds[0]);
    throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(rc));
  }
  char buf[4096];
  ssize_t n;
  while ((n = read(pipe_fds[0], buf, sizeof buf)) > 0) result.stdout_text.append(buf, n);
  close(pipe_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::vector<std::string> plot_figures(const std::string& out_dir,
                                      const std::vector<LabeledTrace>& traces,
                                      const Scenario& scenario, const std::string& title_suffix) {
  const char* python = std::getenv("FFTELEOP_PYTHON");
  std::vector<std::string> argv = {python != nullptr ? python : "/usr/bin/python3",
                                   plot_script_path(), "--out", out_dir};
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
  std::vector<std::string> files;
  std::istringstream lines(result.stdout_text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) files.push_back(line);
  }
  return files;
}

}  // namespace ffteleop
