#include "lab/live/live_run.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

namespace {

// The live programs sit next to `ffteleop` (build/bin, or <prefix>/bin).
std::string sibling_executable(const std::string& name) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::exists(self.parent_path() / name)) return (self.parent_path() / name).string();
  return name;  // from PATH
}

}  // namespace

LiveRun run_live(const LiveSettings& settings, const Scenario& scenario,
                 const std::string& controller, const std::string& out_dir, ProcessGroup& group) {
  const std::string& name = controller;
  const fs::path dir(out_dir);
  fs::create_directories(dir);
  const std::string config = (dir / "scenario.pbtxt").string();
  std::ofstream(config) << to_text(scenario);

  LiveRun run;
  run.controller = controller;
  run.slave_recording = (dir / "slave.rec").string();
  run.master_recording = (dir / "master.rec").string();
  // The folder is this run's: recordings left there by an earlier or
  // interrupted run of it (`ffteleop run` again, a resumed sweep) are removed
  // here, deliberately, because master and slave never overwrite one. A
  // symbolic link is removed itself, not its target.
  for (const std::string& old : {run.slave_recording, run.master_recording}) {
    std::error_code ec;
    fs::remove(old, ec);
    if (ec) {
      throw std::runtime_error(old + ": cannot remove the previous recording: " + ec.message());
    }
  }
  const int master_domain = settings.domain_id;
  const int slave_domain = settings.link ? settings.domain_id + 1 : settings.domain_id;
  // The master runs until its last command, sent at the scenario's end, has
  // reached the slave by the slowest path the forward spec allows.
  const double forward_delay_s = settings.link ? worst_forward_delay_s(*settings.link) : 0.0;
  const double master_duration_s = scenario.simulation.duration_s + forward_delay_s + 0.5;

  std::vector<std::string> slave_args = {
      "--controller", name,   "--record", run.slave_recording,
      "--config",     config, "--domain", std::to_string(slave_domain)};
  std::vector<std::string> master_args = {
      "--record", run.master_recording,          "--config",   config,
      "--domain", std::to_string(master_domain), "--duration", std::to_string(master_duration_s)};
  if (settings.rt) {
    slave_args.push_back("--rt");
    master_args.push_back("--rt");
  }
  if (!settings.secure_dir.empty()) {
    slave_args.insert(slave_args.end(), {"--secure", settings.secure_dir});
    master_args.insert(master_args.end(), {"--secure", settings.secure_dir});
  }

  if (settings.link) {
    run.netem_stats = (dir / "netem.json").string();
    std::cout << "live " << name << ": slave (domain " << slave_domain << ") <- netem [forward '"
              << settings.link->forward.text << "', backward '" << settings.link->backward.text
              << "'] -> master (domain " << master_domain << "), " << scenario.simulation.duration_s
              << " s ..." << std::endl;
  } else {
    std::cout << "live " << name << ": slave and master direct on DDS domain " << master_domain
              << ", " << scenario.simulation.duration_s << " s ..." << std::endl;
  }
  group.start(
      {"slave", sibling_executable("ffteleop-slave"), slave_args, (dir / "slave.log").string()});
  if (settings.link) {
    std::vector<std::string> netem_args = {"--master-domain",    std::to_string(master_domain),
                                           "--slave-domain",     std::to_string(slave_domain),
                                           "--forward",          settings.link->forward.text,
                                           "--backward",         settings.link->backward.text,
                                           "--stats-json",       run.netem_stats,
                                           "--stats-interval-s", "10"};
    // Above master and slave (80): a release must not wait behind their loops.
    if (settings.rt) netem_args.insert(netem_args.end(), {"--rt", "--rt-priority", "90"});
    if (!settings.secure_dir.empty()) {
      netem_args.insert(netem_args.end(), {"--secure", settings.secure_dir});
    }
    group.start(
        {"netem", sibling_executable("ffteleop-netem"), netem_args, (dir / "netem.log").string()});
  }
  group.start({"master", sibling_executable("ffteleop-master"), master_args,
               (dir / "master.log").string()});

  const double budget_s = master_duration_s + settings.extra_timeout_s;
  const auto first = group.wait_any(std::chrono::milliseconds(static_cast<long>(budget_s * 1000)));
  if (group.interrupted()) {
    group.stop_all(std::chrono::milliseconds(3000));
    throw std::runtime_error("interrupted: every child stopped and reaped");
  }
  if (!first) {
    group.stop_all(std::chrono::milliseconds(3000));
    throw std::runtime_error("live " + name + " did not finish within " +
                             std::to_string(static_cast<int>(budget_s)) + " s");
  }
  const bool master_done = first->name == "master" && first->exit_code == 0;
  const std::vector<ChildExit> exits = group.stop_all(std::chrono::milliseconds(3000));
  if (!master_done) {
    throw std::runtime_error(first->name + " exited with status " +
                             std::to_string(first->exit_code) + ": " + first->last_line +
                             " (log: " + (dir / (first->name + ".log")).string() + ")");
  }
  for (const ChildExit& e : exits) {
    if (e.exit_code != 0) {
      throw std::runtime_error(e.name + " exited with status " + std::to_string(e.exit_code) +
                               " at shutdown: " + e.last_line);
    }
  }
  return run;
}

}  // namespace ffteleop
