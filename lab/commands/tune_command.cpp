#include "lab/commands/tune_command.hpp"

#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <thread>

#include "common/edge/rt/realtime.hpp"
#include "lab/report/report.hpp"
#include "lab/sweep/progress.hpp"
#include "lab/sweep/shard.hpp"
#include "lab/tune/tune_report.hpp"
#include "lab/tune/tune_run.hpp"
#include "lab/tune/tune_search.hpp"
#include "lab/tune/tune_slurm.hpp"
#include "lab/tune/tune_spec.hpp"

namespace ffteleop {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

void print_space(const TuneExperiment& t) {
  const tune::TuneSpec& spec = t.spec;
  std::cout << "tune " << t.experiment.name << ": " << spec.params.size()
            << " parameters, controllers";
  for (const std::string& c : spec.controllers) std::cout << " " << c;
  std::cout << "\n";
  for (const tune::Param& p : spec.params) {
    std::cout << "  " << p.path << " in [" << format_axis_value(p.from) << ", "
              << format_axis_value(p.to) << "] "
              << (p.scale == tune::Scale::kLog ? "log" : "linear") << (p.integer ? ", integer" : "")
              << ", base " << format_axis_value(p.base) << ", for ";
    if (p.controllers.empty()) {
      std::cout << "every controller";
    } else {
      for (std::size_t i = 0; i < p.controllers.size(); ++i) {
        std::cout << (i ? ", " : "") << p.controllers[i];
      }
    }
    std::cout << "\n";
  }
  for (const tune::Objective& o : spec.objectives) {
    std::cout << "  objective " << o.name << " (weight " << format_axis_value(o.weight)
              << "):" << (o.claims_distance ? " claims distance" : "") << " " << o.terms.size()
              << " terms\n";
  }
  std::cout << "  constraints: no divergence";
  for (const tune::Constraint& c : spec.constraints) {
    std::cout << ", " << c.metric << (c.min ? " >= " + format_axis_value(*c.min) : "")
              << (c.max ? " <= " + format_axis_value(*c.max) : "") << " ("
              << c.controller.value_or("each controller") << ")";
  }
  const tune::SearchSettings& s = spec.search;
  const tune::Budget b = tune::budget(s, static_cast<std::size_t>(s.starts));
  std::cout << "\n  search: " << s.global << " (" << b.global << " evaluations, base first, "
            << s.global_lanes << (s.global_lanes == 1 ? " lane" : " lanes") << "), then " << s.local
            << " from " << s.starts << " starts (" << b.local_each
            << " evaluations each), tolerance " << format_axis_value(s.tolerance) << ", seed "
            << s.seed << "\n";
}

}  // namespace

int run_tune_command(int argc, char** argv) {
  std::string file, out_dir;
  unsigned jobs = std::max(1U, std::thread::hardware_concurrency());
  bool restart = false, list = false;
  SimulatorOptions simulator_options;
  bool slurm = false;
  TuneSlurmSettings slurm_settings;
  po::options_description options(
      "Usage: ffteleop tune EXPERIMENT_FILE [options]\n\n"
      "Searches the scenario parameters of an experiment file's `tune` section\n"
      "(idl/experiment.proto, docs/tuning.md) for the lowest objective: a weighted sum of\n"
      "metrics and/or the distance of the paper's claim ratios from its figures, under\n"
      "constraints (no run may diverge). NLopt's global derivative-free stage from the\n"
      "base point, then local searches from the best distinct points, seeded: the same\n"
      "file and seed give the same result. Every evaluation is an offline sweep point (the\n"
      "same Simulator), run on all cores; each run is stored in OUT/results.csv and\n"
      "OUT/results.jsonl as it finishes, and a rerun (after ^C too) reuses every stored run\n"
      "whose configuration is unchanged. Writes OUT/report.md (best parameters, metrics,\n"
      "claims, sensitivity, Pareto front), OUT/convergence.csv, OUT/figures/convergence.png,\n"
      "OUT/best.pbtxt (or best-<controller>.pbtxt when parameters apply to some\n"
      "controllers only; for `ffteleop sim --config`), OUT/tune.json and, with two\n"
      "objectives, OUT/pareto.csv.\n\nOptions");
  options.add_options()("help,h", "show this help")(
      "out", po::value(&out_dir), "output directory (default out/tunes/<experiment name>)")(
      "jobs,j", po::value(&jobs)->default_value(jobs), "runs in parallel")(
      "restart", po::bool_switch(&restart), "discard the runs already stored in OUT")(
      "no-plot", "skip the figure and report.html")("seed", po::value<std::uint64_t>(),
                                                    "override the file's search seed")(
      "max-evaluations", po::value<int>(),
      "cap the search's evaluations in all (global stage first; the local searches share "
      "the rest); the sensitivity points come on top")(
      "list", po::bool_switch(&list), "print the parameter space and the search, and exit")(
      "slurm", po::bool_switch(&slurm),
      "run each round's new runs as a Slurm array (docs/cluster.md §5): OUT/rounds/R/"
      "points.pbtxt through `sbatch --array=0-(N-1)` of deploy/slurm/sweep.sbatch (waited "
      "for with squeue), one sweep shard per task; the same result as a local tune, byte "
      "for byte; a failed task stops the tune, and the same command resumes it")(
      "slurm-tasks", po::value(&slurm_settings.tasks)->default_value(slurm_settings.tasks),
      "--slurm: array tasks per round, at most (a round of fewer runs gets fewer)")(
      "slurm-option", po::value(&slurm_settings.options),
      "--slurm: one more sbatch option, e.g. --slurm-option=-pbatch --slurm-option=-c4 "
      "(repeatable; each task's sweep takes --jobs from -c)")(
      "slurm-script", po::value(&slurm_settings.script),
      "--slurm: the array script (default deploy/slurm/sweep.sbatch of the repository "
      "this ffteleop was built in)");
  po::options_description hidden;
  hidden.add_options()("experiment", po::value(&file));
  po::options_description all;
  all.add(options).add(hidden);
  po::positional_options_description positional;
  positional.add("experiment", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  po::notify(vm);
  if (file.empty()) throw po::error("no experiment file given (try 'ffteleop tune --help')");
  if (jobs == 0 || jobs > 1024) throw po::error("--jobs must be in [1, 1024]");
  if (!slurm &&
      (!vm["slurm-tasks"].defaulted() || vm.count("slurm-option") || vm.count("slurm-script"))) {
    throw po::error("--slurm-tasks, --slurm-option and --slurm-script go with --slurm");
  }
  if (slurm) {
    if (slurm_settings.tasks < 1 || slurm_settings.tasks > kMaxShards) {
      throw po::error("--slurm-tasks must be in [1, " + std::to_string(kMaxShards) + "]");
    }
    for (const std::string& o : slurm_settings.options) {
      for (const char* own : {"--array", "-a", "--wait", "-W", "--parsable"}) {
        if (o == own || o.starts_with(std::string(own) + "=") ||
            (std::string(own).size() == 2 && o.starts_with(own))) {
          throw po::error("--slurm-option " + o + ": set by ffteleop tune --slurm");
        }
      }
    }
    std::error_code ec;
    slurm_settings.bin = fs::read_symlink("/proc/self/exe", ec).parent_path().string();
    if (ec) throw std::runtime_error("--slurm: cannot find this ffteleop's folder");
    if (slurm_settings.script.empty()) {
      slurm_settings.script = default_sweep_script(slurm_settings.bin);
      if (slurm_settings.script.empty()) {
        throw po::error("--slurm: no deploy/slurm/sweep.sbatch beside " + slurm_settings.bin +
                        "/../..; give --slurm-script PATH");
      }
    } else if (!fs::exists(slurm_settings.script, ec)) {
      throw po::error("--slurm-script " + slurm_settings.script + ": no such file");
    } else {
      slurm_settings.script = fs::absolute(slurm_settings.script).string();
    }
  }

  TuneExperiment t = load_tune(file);
  if (vm.count("seed")) t.spec.search.seed = vm["seed"].as<std::uint64_t>();
  if (vm.count("max-evaluations")) {
    const int n = vm["max-evaluations"].as<int>();
    if (n < 1) throw po::error("--max-evaluations must be >= 1");
    t.spec.search.max_evaluations = n;
  }
  if (list) {
    print_space(t);
    return 0;
  }
  if (out_dir.empty()) out_dir = (fs::path("out/tunes") / t.experiment.name).string();
  fs::create_directories(out_dir);
  if (restart) {
    fs::remove(fs::path(out_dir) / "results.csv");
    fs::remove(fs::path(out_dir) / "results.jsonl");
  }
  fs::copy_file(file, fs::path(out_dir) / "experiment.pbtxt", fs::copy_options::overwrite_existing);

  const SweepTable table(t.experiment);
  TuneStore store(out_dir, table);
  std::cerr << "ffteleop tune: " << t.experiment.name << ": " << t.spec.params.size()
            << " parameters x " << t.spec.controllers.size() << " controllers, "
            << store.rows_loaded() << " stored runs; " << t.spec.search.global << " then "
            << t.spec.search.local << " on "
            << (slurm ? "Slurm (at most " + std::to_string(slurm_settings.tasks) +
                            " array tasks a round)"
                      : std::to_string(jobs) + " threads")
            << " -> " << out_dir << std::endl;

  rt::install_stop_signals();
  const double start_s = monotonic_seconds();
  TuneRunner runner(t, store, simulator_options, jobs);
  if (slurm) {
    slurm_settings.out_dir = out_dir;
    slurm_settings.file = file;
    runner.set_round_runner([&](std::size_t round, const std::vector<const SweepPoint*>& pending,
                                const std::vector<ExplicitPoint>& points, const auto& sink) {
      return run_slurm_round(slurm_settings, t, round, pending, points, sink);
    });
  }
  std::vector<double> base_values;
  for (const tune::Param& p : t.spec.params) base_values.push_back(p.base);
  const std::vector<double> base_u = tune::to_units(t.spec.params, base_values);

  // The stages: the runner tags each trial; lanes run on threads in lockstep.
  tune::LaneRunner lanes = runner.lane_runner();
  bool local_stage = false;
  const tune::LaneRunner tagged = [&](std::size_t n, const std::function<void(std::size_t)>& body) {
    runner.set_stage(local_stage ? TuneStage::kLocal : TuneStage::kGlobal);
    local_stage = true;  // the first call is the global stage, the second the local one
    lanes(n, body);
  };
  const tune::SearchSummary summary = tune::run_search(t.spec.search, base_u, runner, tagged);
  runner.rethrow_failure();

  std::optional<std::vector<TuneTrial>> sensitivity;
  const TuneTrial* best = runner.best();
  if (!runner.interrupted() && best != nullptr) {
    runner.set_stage(TuneStage::kSensitivity);
    std::vector<std::vector<double>> values;
    for (const tune::SensitivityPoint& s : tune::sensitivity_points(t.spec.params, best->values)) {
      values.push_back(s.values);
    }
    sensitivity = runner.evaluate_values(values);
  }
  runner.end_progress();
  store.finalize(runner.keys_in_order());
  if (runner.interrupted() || (best != nullptr && !sensitivity)) {
    std::cerr << "ffteleop tune: interrupted after " << runner.trials().size()
              << " evaluations; their runs are stored in " << store.csv_path()
              << "; run the same command again to resume" << std::endl;
    return 130;
  }
  const double elapsed_s = monotonic_seconds() - start_s;
  std::cerr << "ffteleop tune: " << runner.trials().size() << " evaluations, " << runner.runs()
            << " runs in " << format_duration(elapsed_s) << " (" << runner.reused() << " reused, "
            << runner.cached() << " repeats)" << std::endl;

  TuneReportInput input;
  input.dir = out_dir;
  input.command_line = lab_command_line(argc, argv);
  input.plot = vm.count("no-plot") == 0;
  input.tune = &t;
  input.trials = &runner.trials();
  input.best = best;
  input.sensitivity = sensitivity ? &*sensitivity : nullptr;
  input.summary = &summary;
  input.runs = runner.runs();
  input.reused = runner.reused();
  input.cached = runner.cached();
  input.elapsed_s = elapsed_s;
  const TuneReport report = write_tune_report(input);
  if (best != nullptr) {
    std::cout << "best: " << describe_values(t.spec.params, best->values) << " (value "
              << best->score.value << ")\n";
  } else {
    std::cout << "best: none feasible (every evaluation diverged or broke a constraint)\n";
  }
  std::cout << "results: " << store.csv_path() << "\n";
  for (const std::string& f : report.files) std::cout << "file: " << f << "\n";
  std::cout << "report: " << report.path << "\n";
  return 0;
}

}  // namespace ffteleop
