#include "lab/commands/sim_command.hpp"

#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "common/core/control/controller_registry.hpp"
#include "common/core/metrics/claims.hpp"
#include "common/core/model/force_profile_source.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/cli/scenario_options.hpp"
#include "common/edge/config/force_profile_csv.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "lab/analysis/metrics_json.hpp"
#include "lab/analysis/trace_csv.hpp"
#include "lab/live/link_impairments.hpp"
#include "lab/report/figures.hpp"
#include "lab/report/html_report.hpp"
#include "lab/report/report.hpp"

namespace ffteleop {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> parse_controllers(const std::string& name) {
  try {
    return resolve_controller_names(name);
  } catch (const std::invalid_argument& error) {
    throw po::error("--controller: " + std::string(error.what()));
  }
}

// With several controllers, FILE.csv becomes FILE-<controller>.csv.
std::string trace_path_for(const std::string& path, const std::string& controller, bool several) {
  if (!several || path.empty()) return path;  // no --trace: no file (not "-<controller>")
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + "-" + controller + p.extension().string()))
      .string();
}

// --idealized: the simulator without the safety path (common/core/site/slave_site.hpp).
SimulatorOptions simulator_options;
// --operator profile:FILE (docs/operator-sources.md); simulator_options points at it.
std::unique_ptr<ForceProfileSource> profile_source;

SimulationResult simulate(const Scenario& scenario, const std::string& controller,
                          const std::string& trace_path,
                          const std::optional<LinkImpairments>& link) {
  Simulator simulator(scenario, controller, offline_links(scenario, link), simulator_options);
  if (trace_path.empty()) return simulator.run();
  TraceCsvWriter trace(trace_path);
  SimulationResult result = simulator.run(&trace);
  trace.close();
  return result;
}

// `metrics_json` (one object) with the run's safety counts added as "safety".
std::string with_safety_json(std::string metrics_json, const SafetyCounts& c) {
  auto by_reason = [](const std::array<std::uint64_t, kRejectReasonCount>& counts) {
    std::string out = "{";
    for (int r = 1; r < kRejectReasonCount; ++r) {
      out += std::string(r > 1 ? ", " : "") + "\"" +
             std::string(reject_reason_name(static_cast<RejectReason>(r))) +
             "\": " + std::to_string(counts[r]);
    }
    return out + "}";
  };
  char hold[32];
  std::snprintf(hold, sizeof hold, "%.3f", c.safe_hold_s);
  const std::string safety =
      std::string("\"safety\": {\"idealized\": ") + (c.idealized ? "true" : "false") +
      ", \"commands_accepted\": " + std::to_string(c.commands[0]) +
      ", \"commands_refused\": " + by_reason(c.commands) +
      ", \"states_accepted\": " + std::to_string(c.states[0]) +
      ", \"states_refused\": " + by_reason(c.states) + ", \"safe_hold_s\": " + hold +
      ", \"safe_hold_entries\": " + std::to_string(c.safe_hold_entries) +
      ", \"deadline_misses\": " + std::to_string(c.deadline_misses) + "}";
  if (!metrics_json.empty() && metrics_json.back() == '}') metrics_json.pop_back();
  return metrics_json + ", " + safety + "}";
}

void print_human(const Scenario& scenario, const SimulationResult& r) {
  const Metrics& m = r.metrics;
  auto show = [](const std::optional<double>& v, double scale) {
    static char buf[8][32];
    static int slot = 0;
    char* out = buf[slot++ % 8];
    if (v) {
      std::snprintf(out, 32, "%.4g", *v * scale);
    } else {
      std::snprintf(out, 32, "—");
    }
    return out;
  };
  std::printf(
      "%-13s rise %s s | overshoot %s mm/s | impact %s mN | settle %s s (20%%: %s s) | TV %s mN "
      "| max|Fc'| %s mN/s%s  [%s]\n",
      r.controller.c_str(), show(m.rise_time_s, 1), show(m.puncture_overshoot_mps, 1e3),
      show(m.impact_force_n, 1e3), show(m.collision_settling_s, 1),
      show(m.collision_settling_20_s, 1), show(m.control_tv_n, 1e3),
      show(m.max_abs_fc_dot_nps, 1e3), m.finite ? "" : "  DIVERGED (non-finite state)",
      scenario.name.c_str());
}

// Runs every registered controller for one configuration into dir/<label>/ with traces and figures.
ConfigurationResult run_configuration(const std::string& report_dir, std::string label,
                                      std::string rationale, const Scenario& scenario,
                                      const Scenario& literal,
                                      const std::optional<LinkImpairments>& link) {
  ConfigurationResult c;
  c.label = std::move(label);
  c.rationale = std::move(rationale);
  c.scenario = scenario;
  c.changes = scenario_differences(literal, scenario);
  c.figure_dir = c.label;
  const fs::path dir = fs::path(report_dir) / c.label;
  fs::create_directories(dir);
  std::vector<LabeledTrace> traces;
  for (const std::string& name : controller_registry().names()) {
    const std::string trace = (dir / ("trace-" + name + ".csv")).string();
    const SimulationResult r = simulate(scenario, name, trace, link);
    print_human(scenario, r);
    c.metrics.put(name, r.metrics);
    traces.push_back({name, trace});
  }
  for (const std::string& file : plot_figures(dir.string(), traces, scenario, c.label)) {
    c.figures.push_back(fs::path(file).filename().string());
  }
  return c;
}

}  // namespace

int run_sim_command(int argc, char** argv) {
  ScenarioOptions scenario_options;
  std::string controller = "all";
  std::string trace_path;
  std::string plot_dir;
  std::string report_dir;
  bool json = false;
  bool idealized = false;
  std::string netem_forward, netem_backward;
  std::string operator_spec = "model";

  po::options_description options(
      "Usage: ffteleop sim [options]\n\n"
      "Runs the paper scenario offline in virtual time (lockstep, deterministic): the same\n"
      "operator, channels, controllers and plant as the live executables.\n\n"
      "Controllers (--controller NAME, or all):\n" +
      controller_list_text() + "\nOptions");
  options.add_options()("help,h", "show this help")(
      "controller", po::value(&controller)->default_value(controller),
      controller_choices().c_str())(
      "trace", po::value(&trace_path),
      "write the slave trajectory as CSV (several controllers: FILE-<controller>.csv)")(
      "json", po::bool_switch(&json),
      "print one JSON metrics object per controller (with the safety path's counts)")(
      "idealized", po::bool_switch(&idealized),
      "bypass the safety path (validators, safe hold): every command applied in full on "
      "arrival")("plot", po::value(&plot_dir), "write paper-style figures (PNG) into DIR")(
      "report", po::value(&report_dir),
      "write DIR/report.md: claim table, metrics and figures for the configured scenario "
      "and paper-calibrated (runs every registered controller)")(
      "netem-forward", po::value(&netem_forward),
      "master -> slave through the netem engine with this spec or schedule (docs/interfaces.md), "
      "e.g. 'delay 100ms 10ms distribution normal loss 5%'; the other direction, if not "
      "given, gets 'delay <its link delay>'")("netem-backward", po::value(&netem_backward),
                                              "slave -> master, the same way")(
      "operator", po::value(&operator_spec)->default_value(operator_spec),
      "where Fh comes from, see docs/operator-sources.md:\n"
      "model: the paper's operator model (default);\n"
      "profile:FILE: a force profile, CSV t_s,force_n[,phase] with t in s since the start, "
      "joined by a clamped cubic spline and held before and after (device is live only)");
  scenario_options.add_to(options);

  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(options).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  po::notify(vm);
  simulator_options.idealized = idealized;
  if (operator_spec.rfind("profile:", 0) == 0 && operator_spec.size() > 8) {
    if (vm.count("report")) throw po::error("--report runs the paper's operator: no --operator");
    profile_source =
        std::make_unique<ForceProfileSource>(read_force_profile_csv(operator_spec.substr(8)));
    simulator_options.operator_source = profile_source.get();
  } else if (operator_spec != "model") {
    throw po::error("--operator '" + operator_spec +
                    "': offline, allowed are model and profile:FILE (device is live only)");
  }

  const Scenario scenario = scenario_options.resolve();
  if (scenario_options.print_config) {
    std::cout << to_text(scenario);
    return 0;
  }
  const std::vector<std::string> controllers = parse_controllers(controller);
  std::optional<LinkImpairments> link;
  if (vm.count("netem-forward") || vm.count("netem-backward")) {
    link = link_impairments(
        scenario, vm.count("netem-forward") ? std::optional(netem_forward) : std::nullopt,
        vm.count("netem-backward") ? std::optional(netem_backward) : std::nullopt);
  }

  if (!report_dir.empty()) {
    if (controllers.size() != controller_registry().entries().size()) {
      throw po::error("--report compares every registered controller: use --controller all");
    }
    const Scenario literal = preset_scenario("paper");
    std::vector<ConfigurationResult> configurations;
    configurations.push_back(run_configuration(
        report_dir, scenario.name,
        scenario.name == "paper"
            ? "The paper's parameters as stated, in SI units, with docs/model.md §7's decisions."
            : "The scenario as configured on the command line.",
        scenario, literal, link));
    if (scenario.name != "paper-calibrated") {
      configurations.push_back(run_configuration(
          report_dir, "paper-calibrated",
          "docs/model.md §7's calibrated configuration: learning rates βε = βα raised 10⁵-fold "
          "(1e4), all else literal, so that the networks adapt within the run and act as a "
          "fast high-gain compensator. It is the closest picture a ≈340-run search found; it "
          "is *not* the paper's stated parameters.",
          preset_scenario("paper-calibrated"), literal, link));
    }
    write_report(report_dir, configurations, lab_command_line(argc, argv));
    const std::string html = write_html_report((fs::path(report_dir) / "report.md").string());
    std::cout << "\n"
              << claim_table_markdown(configurations) << "\nreport: " << report_dir
              << "/report.md\nreport: " << html << "\n";
    return 0;
  }

  std::vector<LabeledTrace> traces;
  std::string plot_trace_dir;
  if (!plot_dir.empty()) {
    fs::create_directories(plot_dir);
    plot_trace_dir = plot_dir;
  }
  std::vector<std::string> paths;
  for (const std::string& name : controllers) {
    std::string path = trace_path_for(trace_path, name, controllers.size() > 1);
    if (path.empty() && !plot_trace_dir.empty()) {
      path = (fs::path(plot_trace_dir) / ("trace-" + name + ".csv")).string();
    }
    paths.push_back(path);
  }
  // The runs are independent and deterministic: with several controllers they
  // run on their own threads, and print in order. A force profile source is
  // one object every run resets, so with --operator profile they run in turn.
  std::vector<std::future<SimulationResult>> runs;
  const auto policy = controllers.size() > 1 && simulator_options.operator_source == nullptr
                          ? std::launch::async
                          : std::launch::deferred;
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    runs.push_back(
        std::async(policy, [&, i] { return simulate(scenario, controllers[i], paths[i], link); }));
  }
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    const std::string& name = controllers[i];
    const std::string& path = paths[i];
    const SimulationResult r = runs[i].get();
    if (json) {
      std::cout << with_safety_json(metrics_to_json(name, scenario.name, r.metrics), r.safety)
                << "\n";
    } else {
      print_human(scenario, r);
    }
    if (!path.empty()) traces.push_back({name, path});
  }
  if (!plot_dir.empty()) {
    for (const std::string& file : plot_figures(plot_dir, traces, scenario, scenario.name)) {
      if (!json) std::cout << "figure: " << file << "\n";
    }
  }
  return 0;
}

}  // namespace ffteleop
