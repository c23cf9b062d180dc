#include "lab/commands/run_command.hpp"

#include <unistd.h>

#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "common/core/control/controller_registry.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/cli/scenario_options.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "lab/live/link_impairments.hpp"
#include "lab/live/live_run.hpp"
#include "lab/report/live_report.hpp"

namespace ffteleop {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

struct RunSettings {
  std::vector<std::string> controllers;  // registry names
  std::string out_dir;
  LiveSettings live;
};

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
      "same impairments.\n\n"
      "Controllers (--controller NAME, or all):\n" +
      controller_list_text() + "\nOptions");
  options.add_options()("help,h", "show this help")(
      "controller", po::value(&controller)->default_value(controller),
      controller_choices().c_str())("out",
                                    po::value(&settings.out_dir)->default_value(settings.out_dir),
                                    "output directory (recordings, logs, report)")(
      "domain", po::value(&settings.live.domain_id)->default_value(settings.live.domain_id),
      "DDS domain of the master side (with netem the slave side is DOMAIN + 1)")(
      "netem-forward", po::value<std::string>(),
      "impairment master -> slave, a tc-netem spec or schedule (default: 'delay <the "
      "scenario's link.forward_delay_s>', 100ms for the paper)")(
      "netem-backward", po::value<std::string>(),
      "impairment slave -> master (default: 'delay <link.backward_delay_s>')")(
      "no-netem", "master and slave direct on one domain, no added delay (offline: zero delay)")(
      "rt", po::bool_switch(&settings.live.rt), "pass --rt to master, netem and slave")(
      "secure", po::value(&settings.live.secure_dir),
      "DDS Security for master, netem and slave with the material in DIR (made by "
      "deploy/security/make-pki.sh DIR)")("no-plot", "skip the figures")(
      "view", po::value<int>()->implicit_value(8765),
      "serve live plots while the runs last: ffteleop-view on port PORT of 127.0.0.1 "
      "(8765 when no PORT is given, 0: any free port), a reader of the run's domains; "
      "prints its URL (a web page, and Foxglove's WebSocket)")(
      "mcap", po::bool_switch(&settings.live.mcap),
      "after each run, OUT/live/<controller>/run.mcap from its recordings (Foxglove)")(
      "no-status",
      "no status line (by default one on a terminal: elapsed time, slave status, force, "
      "round trip, netem drops, redrawn every second)");
  scenario_options.add_to(options);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(options).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  po::notify(vm);
  plot = vm.count("no-plot") == 0;
  try {
    settings.controllers = resolve_controller_names(controller);
  } catch (const std::invalid_argument& error) {
    throw po::error("--controller: " + std::string(error.what()));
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
    settings.live.link =
        link_impairments(scenario, given("netem-forward"), given("netem-backward"));
  }

  settings.live.status = vm.count("no-status") == 0 && isatty(STDERR_FILENO) == 1;

  // The view first, in a group of its own: it stays up across the runs (each
  // run stops its own children), and a view that cannot start (its port
  // taken) stops us before any run.
  ProcessGroup view_group;
  if (vm.count("view")) {
    const int port = vm["view"].as<int>();
    if (port < 0 || port > 65535) throw po::error("--view: a port is 0-65535");
    fs::create_directories(settings.out_dir);
    ViewSettings view;
    view.port = port;
    view.master_domain = settings.live.domain_id;
    if (settings.live.link) view.slave_domain = settings.live.domain_id + 1;
    view.secure_dir = settings.live.secure_dir;
    view.log_path = (fs::path(settings.out_dir) / "view.log").string();
    view.stats_json = (fs::path(settings.out_dir) / "view.json").string();
    const ViewAddress address = start_view(view, view_group);
    std::cout << "\nview: " << address.http_url << " (Foxglove: " << address.ws_url << ")\n"
              << std::endl;
  }
  ProcessGroup group;
  std::vector<LiveRun> runs;
  for (const std::string& name : settings.controllers) {
    runs.push_back(run_live(settings.live, scenario, name,
                            (fs::path(settings.out_dir) / "live" / name).string(), group));
  }
  if (vm.count("view")) stop_view(view_group);
  const LiveReport report =
      write_live_report(settings.out_dir, scenario, settings.live.link, runs, plot);
  if (!report.claim_table.empty()) std::cout << "\n" << report.claim_table << "\n";
  std::cout << "report: " << report.path << "\n";
  if (!report.html_path.empty()) std::cout << "report: " << report.html_path << "\n";
  return 0;
}

}  // namespace ffteleop
