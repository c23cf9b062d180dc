#include "lab/run_command.hpp"

#include <unistd.h>

#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "common/cli/scenario_options.hpp"
#include "common/control/controller.hpp"
#include "common/scenario/scenario_io.hpp"
#include "common/sim/simulator.hpp"
#include "lab/link_impairments.hpp"
#include "lab/live_report.hpp"
#include "lab/process_group.hpp"

namespace ffteleop {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

// The live programs sit next to `ffteleop` (build/bin, or <prefix>/bin).
std::string sibling_executable(const std::string& name) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::exists(self.parent_path() / name)) return (self.parent_path() / name).string();
  return name;  // from PATH
}

struct RunSettings {
  std::vector<ControllerKind> controllers;
  std::string out_dir;
  int domain_id = 0;  // the master side; with netem the slave side is domain_id + 1
  bool rt = false;
  double extra_timeout_s = 60.0;
  std::optional<LinkImpairments> link;  // nullopt: master and slave direct
};

// One live experiment: slave and master as two processes, until the master ends.
LiveRun run_one(const RunSettings& settings, const Scenario& scenario, ControllerKind kind,
                ProcessGroup& group) {
  const std::string name(controller_name(kind));
  const fs::path dir = fs::path(settings.out_dir) / "live" / name;
  fs::create_directories(dir);
  const std::string config = (dir / "scenario.pbtxt").string();
  std::ofstream(config) << to_text(scenario);

  LiveRun run;
  run.controller = kind;
  run.slave_recording = (dir / "slave.rec").string();
  run.master_recording = (dir / "master.rec").string();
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

}  // namespace

int run_run_command(int argc, char** argv) {
  ScenarioOptions scenario_options;
  std::string controller = "all";
  RunSettings settings;
  settings.out_dir = "out/live";
  bool plot = true;
  po::options_description options(
      "Usage: ffteleop run [options]\n\n"
      "Runs the paper experiment live on localhost: ffteleop-slave, ffteleop-netem and\n"
      "ffteleop-master as separate processes over Fast DDS, master and slave on separate\n"
      "domains so that every sample passes netem (one controller after another), then\n"
      "writes OUT/report.md with the live metrics next to the offline simulator's on the\n"
      "same impairments.\n\nOptions");
  options.add_options()("help,h", "show this help")(
      "controller", po::value(&controller)->default_value(controller),
      "direct | backstepping | tuning | all")(
      "out", po::value(&settings.out_dir)->default_value(settings.out_dir),
      "output directory (recordings, logs, report)")(
      "domain", po::value(&settings.domain_id)->default_value(settings.domain_id),
      "DDS domain of the master side (with netem the slave side is DOMAIN + 1)")(
      "netem-forward", po::value<std::string>(),
      "impairment master -> slave, a tc-netem spec or schedule (default: 'delay <the "
      "scenario's link.forward_delay_s>', 100ms for the paper)")(
      "netem-backward", po::value<std::string>(),
      "impairment slave -> master (default: 'delay <link.backward_delay_s>')")(
      "no-netem", "master and slave direct on one domain, no added delay (offline: zero delay)")(
      "rt", po::bool_switch(&settings.rt), "pass --rt to master, netem and slave")(
      "no-plot", "skip the figures");
  scenario_options.add_to(options);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(options).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  po::notify(vm);
  plot = vm.count("no-plot") == 0;
  if (controller == "all") {
    settings.controllers = {ControllerKind::kDirect, ControllerKind::kBackstepping,
                            ControllerKind::kTuning};
  } else if (auto kind = parse_controller_name(controller)) {
    settings.controllers = {*kind};
  } else {
    throw po::error("--controller " + controller +
                    ": expected direct, backstepping, tuning or all");
  }
  Scenario scenario = scenario_options.resolve();
  if (vm.count("no-netem")) {
    if (vm.count("netem-forward") || vm.count("netem-backward")) {
      throw po::error("--no-netem and --netem-forward/--netem-backward exclude each other");
    }
    scenario.link.forward_delay_s = 0.0;  // what the live link then is, offline too
    scenario.link.backward_delay_s = 0.0;
  } else {
    auto given = [&](const char* name) {
      return vm.count(name) ? std::optional(vm[name].as<std::string>()) : std::nullopt;
    };
    settings.link = link_impairments(scenario, given("netem-forward"), given("netem-backward"));
  }

  ProcessGroup group;
  std::vector<LiveRun> runs;
  for (ControllerKind kind : settings.controllers) {
    runs.push_back(run_one(settings, scenario, kind, group));
  }
  const LiveReport report =
      write_live_report(settings.out_dir, scenario, settings.link, runs, plot);
  if (!report.claim_table.empty()) std::cout << "\n" << report.claim_table << "\n";
  std::cout << "report: " << report.path << "\n";
  return 0;
}

}  // namespace ffteleop
