#include "lab/live/live_run.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "common/edge/config/scenario_io.hpp"
#include "lab/export/recording_export.hpp"
#include "lab/live/run_status.hpp"

namespace ffteleop {

namespace fs = std::filesystem;

// The live programs sit next to `ffteleop` (build/bin, or <prefix>/bin).
std::string sibling_executable(const std::string& name) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::exists(self.parent_path() / name)) return (self.parent_path() / name).string();
  return name;  // from PATH
}

namespace {

void write_run_mcap(const LiveRun& run, const fs::path& dir) {
  const std::string path = (dir / "run.mcap").string();
  try {
    const ExportSummary summary = export_mcap({run.slave_recording, run.master_recording}, path);
    for (const std::string& w : summary.warnings) std::cerr << "mcap: warning: " << w << "\n";
    std::cout << "mcap: " << path << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "mcap: " << path << " not written: " << e.what()
              << " (the run's recordings are kept)" << std::endl;
  }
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
  std::optional<ChildExit> first;
  {
    // A reader of the master side on a thread of its own, gone before
    // anything below prints.
    std::optional<RunStatus> status;
    if (settings.status) {
      status.emplace(RunStatusSettings{settings.status_label.empty() ? name : settings.status_label,
                                       scenario.simulation.duration_s, master_domain,
                                       settings.link.has_value(), settings.secure_dir},
                     stderr);
    }
    first = group.wait_any(std::chrono::milliseconds(static_cast<long>(budget_s * 1000)));
  }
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
  if (settings.mcap) write_run_mcap(run, dir);
  return run;
}

std::optional<ViewAddress> parse_view_ready_line(const std::string& line) {
  static const std::string prefix = "ffteleop-view: ";
  static const std::string middle = " (Foxglove WebSocket ";
  if (line.rfind(prefix + "http://", 0) != 0) return std::nullopt;
  const std::size_t m = line.find(middle, prefix.size());
  if (m == std::string::npos || line.size() < m + middle.size() + 1 || line.back() != ')') {
    return std::nullopt;
  }
  ViewAddress a;
  a.http_url = line.substr(prefix.size(), m - prefix.size());
  a.ws_url = line.substr(m + middle.size(), line.size() - 1 - (m + middle.size()));
  if (a.ws_url.rfind("ws://", 0) != 0) return std::nullopt;
  return a;
}

ViewAddress start_view(const ViewSettings& settings, ProcessGroup& group) {
  std::vector<std::string> args = {"--domain", std::to_string(settings.master_domain), "--port",
                                   std::to_string(settings.port)};
  if (settings.slave_domain) {
    args.insert(args.end(), {"--slave-domain", std::to_string(*settings.slave_domain)});
  }
  if (!settings.secure_dir.empty()) args.insert(args.end(), {"--secure", settings.secure_dir});
  if (!settings.stats_json.empty()) args.insert(args.end(), {"--stats-json", settings.stats_json});
  group.start({"view", sibling_executable("ffteleop-view"), args, settings.log_path});
  const auto fail = [&](const std::string& why) {
    group.stop_all(std::chrono::milliseconds(2000));
    return std::runtime_error("ffteleop-view " + why + " (log: " + settings.log_path + ")");
  };
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::milliseconds(static_cast<long>(settings.ready_timeout_s * 1e3));
  for (;;) {
    {
      std::ifstream log(settings.log_path);
      std::string line;
      while (std::getline(log, line)) {
        if (auto address = parse_view_ready_line(line)) return *address;
      }
    }
    if (const auto exit = group.wait_any(std::chrono::milliseconds(50))) {
      throw fail("exited with status " + std::to_string(exit->exit_code) +
                 " before it was ready: " + exit->last_line);
    }
    if (group.interrupted()) throw fail("start interrupted");
    if (std::chrono::steady_clock::now() > deadline) {
      throw fail("not ready within " + std::to_string(static_cast<int>(settings.ready_timeout_s)) +
                 " s");
    }
  }
}

void stop_view(ProcessGroup& group) {
  for (const ChildExit& e : group.stop_all(std::chrono::milliseconds(3000))) {
    if (e.exit_code != 0) {
      std::cerr << "warning: " << e.name << " exited with status " << e.exit_code << ": "
                << e.last_line << std::endl;
    }
  }
}

}  // namespace ffteleop
