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
      "deploy/security/make-pki.sh DIR)")("no-plot", "skip the figures");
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

  ProcessGroup group;
  std::vector<LiveRun> runs;
  for (const std::string& name : settings.controllers) {
    runs.push_back(run_live(settings.live, scenario, name,
                            (fs::path(settings.out_dir) / "live" / name).string(), group));
  }
  const LiveReport report =
      write_live_report(settings.out_dir, scenario, settings.live.link, runs, plot);
  if (!report.claim_table.empty()) std::cout << "\n" << report.claim_table << "\n";
  std::cout << "report: " << report.path << "\n";
  if (!report.html_path.empty()) std::cout << "report: " << report.html_path << "\n";
  return 0;
}

}  // namespace ffteleop
