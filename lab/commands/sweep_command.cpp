#include "lab/commands/sweep_command.hpp"

#include <unistd.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "common/core/link/link_layers.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "common/edge/rt/realtime.hpp"
#include "ffteleop/version.hpp"
#include "lab/analysis/recording_analysis.hpp"
#include "lab/live/live_run.hpp"
#include "lab/report/report.hpp"
#include "lab/report/sweep_report.hpp"
#include "lab/sweep/experiment.hpp"
#include "lab/sweep/offline_runner.hpp"
#include "lab/sweep/progress.hpp"
#include "lab/sweep/shard.hpp"
#include "lab/sweep/sweep_merge.hpp"
#include "lab/sweep/sweep_results.hpp"

namespace ffteleop {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// --idealized: offline points without the safety path (common/core/site/slave_site.hpp).
SimulatorOptions offline_simulator_options;

// Redraws a bar on a terminal; prints a line per 10 % (or per minute) otherwise.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(std::size_t total, std::size_t skipped)
      : tty_(isatty(STDERR_FILENO) == 1), start_(Clock::now()) {
    p_.total = total;
    p_.done = p_.skipped = skipped;
  }

  void finished_one() { ++p_.done; }

  void show(bool force = false) {
    p_.elapsed_s = seconds_since(start_);
    if (tty_) {
      if (!force && p_.elapsed_s - last_s_ < 0.2) return;
      std::cerr << "\r" << progress_bar(p_, 30) << "\x1b[K" << std::flush;
    } else {
      const std::size_t tenth = p_.total == 0 ? 10 : 10 * p_.done / p_.total;
      if (p_.done == last_done_ ||
          (!force && tenth == last_tenth_ && p_.elapsed_s - last_s_ < 60)) {
        return;
      }
      last_tenth_ = tenth;
      last_done_ = p_.done;
      std::cerr << progress_line("sweep", p_) << std::endl;
    }
    last_s_ = p_.elapsed_s;
  }

  void end() {
    show(true);
    if (tty_) std::cerr << "\n";
  }

  // Before a live point's own lines: the bar keeps its line on a terminal.
  void break_line() {
    if (tty_) std::cerr << "\n";
  }

  double elapsed_s() const { return seconds_since(start_); }

 private:
  bool tty_;
  Clock::time_point start_;
  Progress p_;
  double last_s_ = -1.0;
  std::size_t last_tenth_ = static_cast<std::size_t>(-1);
  std::size_t last_done_ = static_cast<std::size_t>(-1);
};

SweepOutcome analyze_live(const LiveRun& run, double divergence_speed_mps, double wall_time_s) {
  const Recording master = read_recording(run.master_recording);
  const Recording slave = read_recording(run.slave_recording);
  const RunAnalysis a = analyze_run({&master, &slave});
  for (const std::string& w : a.warnings) std::cerr << "ffteleop sweep: warning: " << w << "\n";
  if (!a.metrics) throw std::runtime_error(run.slave_recording + ": no slave trajectory");
  SweepOutcome o;
  o.metrics = *a.metrics;
  o.diverged = is_diverged(o.metrics, divergence_speed_mps);
  o.wall_time_s = wall_time_s;
  if (a.forward_delay && a.forward_delay->count > 0)
    o.forward_delay_p50_ms = a.forward_delay->p50_ms;
  if (a.backward_delay && a.backward_delay->count > 0) {
    o.backward_delay_p50_ms = a.backward_delay->p50_ms;
  }
  if (a.round_trip && a.round_trip->count > 0) o.round_trip_p50_ms = a.round_trip->p50_ms;
  if (a.slave_side) o.safe_hold_s = a.slave_side->safe_hold_s;
  return o;
}

// Live: one point after another through master, netem and slave processes.
bool run_live_points(const std::vector<const SweepPoint*>& pending, const Experiment& e,
                     const SweepTable& table, SweepStore& store, ProgressPrinter& progress,
                     const std::string& out_dir, const LiveSettings& base,
                     std::optional<int> view_port) {
  // The view first, in a group of its own: every point has netem between
  // DOMAIN and DOMAIN + 1, so one view serves them all, up across the points.
  ProcessGroup view_group;
  if (view_port && !pending.empty()) {
    ViewSettings view;
    view.port = *view_port;
    view.master_domain = base.domain_id;
    view.slave_domain = base.domain_id + 1;
    view.secure_dir = base.secure_dir;
    view.log_path = (fs::path(out_dir) / "view.log").string();
    view.stats_json = (fs::path(out_dir) / "view.json").string();
    const ViewAddress address = start_view(view, view_group);
    std::cout << "\nview: " << address.http_url << " (Foxglove: " << address.ws_url << ")\n"
              << std::endl;
  }
  ProcessGroup group;
  for (const SweepPoint* p : pending) {
    LiveSettings settings = base;
    settings.link = p->link ? *p->link : link_impairments(p->scenario, std::nullopt, std::nullopt);
    settings.status_label = p->key;
    std::string folder = std::to_string(p->index) + "-" + p->key;
    for (char& c : folder) {
      if (c == '|' || c == '=' || c == '/') c = '_';
    }
    progress.break_line();
    const Clock::time_point start = Clock::now();
    LiveRun run;
    try {
      run = run_live(settings, p->scenario, p->controller,
                     (fs::path(out_dir) / "live" / folder).string(), group);
    } catch (const std::exception&) {
      if (group.interrupted()) return false;
      throw;
    }
    const SweepOutcome outcome = analyze_live(run, e.divergence_speed_mps, seconds_since(start));
    store.append(*p, table.csv_row(*p, outcome), table.json_row(*p, outcome), outcome.wall_time_s);
    progress.finished_one();
    progress.show(true);
  }
  if (view_port && !pending.empty()) stop_view(view_group);
  return true;
}

// The report of a sweep folder and what the command prints about it.
void report_and_print(const SweepReportInput& input, const SweepStore* store) {
  const SweepReport report = write_sweep_report(input);
  const fs::path dir(input.dir);
  std::cout << "results: " << (store ? store->csv_path() : (dir / "results.csv").string()) << "\n"
            << "results: " << (store ? store->jsonl_path() : (dir / "results.jsonl").string())
            << "\n";
  for (const std::string& f : report.figures) std::cout << "figure: " << f << "\n";
  if (!report.boundaries.empty()) std::cout << "\n" << report.boundaries << "\n";
  std::cout << "report: " << report.path << "\n";
}

// `ffteleop sweep --merge OUT DIR...` (docs/cluster.md §3).
int run_merge(const std::string& out, const std::vector<std::string>& dirs, bool plot,
              const std::string& command_line) {
  MergedSweep merged;
  try {
    merged = merge_shards(out, dirs);
  } catch (const MergeError& e) {
    throw ConfigError(std::string("--merge: refused, nothing written: ") + e.what());
  }
  const std::size_t n = merged.shards.size();
  std::cerr << "ffteleop sweep: " << merged.experiment.name << ": merged " << n << " shards, "
            << merged.rows << " points -> " << out << std::endl;
  // The report states how the rows were made: the merge, then the shards' own
  // commands (the first 10).
  std::string command = command_line;
  for (std::size_t i = 0; i < n && i < 10; ++i) {
    const ShardFolder& s = merged.shards[i];
    command += "\n# shard " + shard_text(s.manifest.shard) + ": " + s.manifest.command;
  }
  if (n > 10) command += "\n# ... and " + std::to_string(n - 10) + " more shards";
  SweepReportInput input;
  input.dir = out;
  input.experiment = &merged.experiment;
  input.mode = merged.shards.front().manifest.mode;
  input.command_line = command;
  input.plot = plot;
  report_and_print(input, nullptr);
  return 0;
}

void write_manifest(const std::string& out_dir, const ShardManifest& manifest) {
  const fs::path path = fs::path(out_dir) / kShardManifestFile;
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << manifest_json(manifest);
    f.close();
    if (!f) throw std::runtime_error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, path);
}

}  // namespace

int run_sweep_command(int argc, char** argv) {
  std::string file, out_dir, shard_arg, merge_out;
  std::vector<std::string> inputs;
  unsigned jobs = std::max(1U, std::thread::hardware_concurrency());
  bool live = false, restart = false, list = false;
  std::string passivity;
  const std::string passivity_help =
      "METHOD[,METHOD...]: sweep the passivity layer (" + link_layers().joined_names() +
      ") as an axis: replaces the values of the file's axis of strings that sets "
      "passivity.method, or adds an axis \"passivity\" (varying fastest) that does";
  LiveSettings live_settings;
  po::options_description options(
      "Usage: ffteleop sweep EXPERIMENT_FILE [options]\n\n"
      "Runs every point of an experiment (idl/experiment.proto, examples in\n"
      "deploy/experiments/): each combination of its axes' values with each controller.\n"
      "Offline (default) the points run in virtual time on all cores, each deterministic;\n"
      "--live runs them one after another through ffteleop-master, -netem and -slave.\n"
      "Writes OUT/results.csv and OUT/results.jsonl (one row per point: every metric and\n"
      "parameter), OUT/figures/ (each metric against each axis, one line per controller,\n"
      "the stability boundary marked) and OUT/report.md. A rerun skips the points already\n"
      "in OUT whose configuration is unchanged, so an interrupted sweep resumes.\n\n"
      "On a cluster (docs/cluster.md): --shard K/N runs point i when i % N == K - 1 and\n"
      "writes OUT/shard.json beside the rows (no report); `ffteleop sweep --merge OUT DIR...`\n"
      "checks the N shard folders and writes the results, figures and report the\n"
      "single-machine sweep would have.\n\nOptions");
  options.add_options()("help,h", "show this help")(
      "out", po::value(&out_dir), "output directory (default out/sweeps/<experiment name>)")(
      "jobs,j", po::value(&jobs)->default_value(jobs), "offline: points run in parallel")(
      "live", po::bool_switch(&live), "run the points live (real processes, real time)")(
      "rt", po::bool_switch(&live_settings.rt), "--live: pass --rt to master, netem and slave")(
      "domain", po::value(&live_settings.domain_id)->default_value(0),
      "--live: DDS domain of the master side (the slave side is DOMAIN + 1)")(
      "restart", po::bool_switch(&restart), "discard the results already in OUT")(
      "list", po::bool_switch(&list), "print the points and exit")(
      "idealized", po::bool_switch(&offline_simulator_options.idealized),
      "offline: bypass the safety path (validators, safe hold); such points have their "
      "own digests, so OUT never mixes them with default ones")(
      "no-plot", "skip the figures (and the report's figures)")("passivity", po::value(&passivity),
                                                                passivity_help.c_str())(
      "view", po::value<int>()->implicit_value(8765),
      "--live: serve live plots of the points as they run: ffteleop-view on port PORT of "
      "127.0.0.1 (8765 when no PORT is given, 0: any free port), one for the whole sweep")(
      "mcap", po::bool_switch(&live_settings.mcap),
      "--live: after each point, run.mcap from its recordings in its folder (Foxglove)")(
      "no-status", "--live: no status line per point (by default one on a terminal)")(
      "shard", po::value(&shard_arg),
      "K/N: run only the points whose index i has i % N == K - 1 (1 <= K <= N <= 10000), "
      "into OUT (default out/sweeps/<name>/shard-K) with OUT/shard.json for the merge; no "
      "report")("merge", po::value(&merge_out),
                "OUT: `ffteleop sweep --merge OUT DIR...` merges the shard folders DIR... "
                "(all N of them) into OUT: results, figures and report as the "
                "single-machine sweep; refuses, writing nothing, a set with a shard missing, "
                "twice, incomplete or of another experiment");
  po::options_description hidden;
  hidden.add_options()("inputs", po::value(&inputs));
  po::options_description all;
  all.add(options).add(hidden);
  po::positional_options_description positional;
  positional.add("inputs", -1);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  po::notify(vm);
  if (vm.count("merge")) {
    for (const char* o : {"shard", "out", "list", "passivity", "view"}) {
      if (vm.count(o) && !vm[o].defaulted())
        throw po::error(std::string("--merge does not take --") + o);
    }
    if (live || restart || offline_simulator_options.idealized || live_settings.rt ||
        live_settings.mcap || vm.count("no-status") || !vm["jobs"].defaulted() ||
        !vm["domain"].defaulted()) {
      throw po::error("--merge takes only OUT, the shard folders and --no-plot");
    }
    if (merge_out.empty()) throw po::error("--merge: OUT is empty");
    if (inputs.empty()) throw po::error("--merge OUT DIR...: no shard folders given");
    return run_merge(merge_out, inputs, vm.count("no-plot") == 0, lab_command_line(argc, argv));
  }
  if (inputs.size() > 1) {
    throw po::error("one experiment file, got " + std::to_string(inputs.size()) + " (" + inputs[0] +
                    ", " + inputs[1] + (inputs.size() > 2 ? ", ..." : "") +
                    "); shard folders are merged with --merge OUT DIR...");
  }
  if (!inputs.empty()) file = inputs.front();
  std::optional<ShardSpec> shard;
  if (vm.count("shard")) shard = parse_shard_spec(shard_arg);
  if (live && offline_simulator_options.idealized) {
    throw po::error("--idealized applies to offline sweeps only");
  }
  if (file.empty()) throw po::error("no experiment file given (try 'ffteleop sweep --help')");
  if (jobs == 0 || jobs > 1024) throw po::error("--jobs must be in [1, 1024]");
  if (!live && (live_settings.rt || vm["domain"].as<int>() != 0)) {
    throw po::error("--rt and --domain apply to --live sweeps only");
  }
  if (!live && (vm.count("view") || live_settings.mcap || vm.count("no-status"))) {
    throw po::error("--view, --mcap and --no-status apply to --live sweeps only");
  }
  std::optional<int> view_port;
  if (vm.count("view")) {
    view_port = vm["view"].as<int>();
    if (*view_port < 0 || *view_port > 65535) throw po::error("--view: a port is 0-65535");
  }
  live_settings.status = live && vm.count("no-status") == 0 && isatty(STDERR_FILENO) == 1;

  Experiment experiment = load_experiment(file);
  std::vector<std::string> methods;
  if (vm.count("passivity")) {
    std::size_t begin = 0;
    for (;;) {
      const std::size_t comma = passivity.find(',', begin);
      const std::string name = passivity.substr(begin, comma - begin);
      if (!name.empty()) methods.push_back(name);
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    override_passivity_axis(experiment, methods);
  }
  if (offline_simulator_options.idealized) mark_idealized(experiment);
  // A shard runs its share of the points (docs/cluster.md §1); rows and
  // digests are those of the whole experiment, so the merge puts them together.
  std::vector<const SweepPoint*> points;
  if (shard) {
    points = shard_points(experiment.points, *shard);
  } else {
    for (const SweepPoint& p : experiment.points) points.push_back(&p);
  }
  if (list) {
    for (const SweepPoint* p : points) {
      std::cout << p->index << " " << p->key << "  "
                << (p->link ? "forward '" + p->link->forward.text + "' backward '" +
                                  p->link->backward.text + "'"
                            : "constant delays")
                << "\n";
    }
    return 0;
  }
  if (out_dir.empty()) {
    out_dir = (fs::path("out/sweeps") / experiment.name).string();
    if (shard) out_dir = (fs::path(out_dir) / ("shard-" + std::to_string(shard->k))).string();
  }
  fs::create_directories(out_dir);
  if (restart) {
    for (const char* f : {"results.csv", "results.jsonl", "timing.csv"}) {
      fs::remove(fs::path(out_dir) / f);
    }
  }
  // A folder is a shard's only while a shard runs in it: a whole sweep there
  // is no longer one (the merge refuses folders without the manifest).
  fs::remove(fs::path(out_dir) / kShardManifestFile);
  if (methods.empty()) {
    fs::copy_file(file, fs::path(out_dir) / "experiment.pbtxt",
                  fs::copy_options::overwrite_existing);
  } else {
    // The copy states the axis --passivity gave, so `ffteleop report OUT` sees the same points.
    std::ofstream copy(fs::path(out_dir) / "experiment.pbtxt", std::ios::binary);
    copy << "# " << file << " with --passivity " << passivity << "\n"
         << experiment_text_with_passivity(file, methods);
    if (!copy) throw std::runtime_error(out_dir + "/experiment.pbtxt: cannot write");
  }

  const SweepTable table(experiment);
  SweepStore store(out_dir, table.csv_header(), points);
  if (shard) {
    // Written before any point runs: a task that dies leaves a folder the
    // merge recognizes and calls incomplete, naming the command that resumes it.
    ShardManifest manifest;
    manifest.experiment = experiment.name;
    manifest.shard = *shard;
    manifest.mode = live ? "live" : "offline";
    manifest.idealized = offline_simulator_options.idealized;
    manifest.version = kVersion;
    manifest.file = file;
    manifest.command = lab_command_line(argc, argv);
    manifest.points = experiment.points.size();
    manifest.experiment_digest = experiment_digest(experiment.points);
    manifest.shard_points = points.size();
    manifest.shard_digest = points_digest(points);
    write_manifest(out_dir, manifest);
  }
  std::vector<const SweepPoint*> pending;
  for (const SweepPoint* p : points) {
    if (!store.finished(*p)) pending.push_back(p);
  }
  const std::size_t total = experiment.points.size();
  std::cerr << "ffteleop sweep: " << experiment.name << ": ";
  if (shard) std::cerr << "shard " << shard_text(*shard) << ": " << points.size() << " of ";
  std::cerr << total << " points (" << total / experiment.controllers.size() << " combinations x "
            << experiment.controllers.size() << " controllers), "
            << (points.size() - pending.size()) << " already done";
  if (store.rows_discarded() > 0) {
    std::cerr << ", " << store.rows_discarded() << " stale rows dropped";
  }
  std::cerr << "; running " << pending.size() << (live ? " live" : " offline");
  if (!live) std::cerr << " on " << jobs << " threads";
  std::cerr << " -> " << out_dir << std::endl;

  if (!live) rt::install_stop_signals();  // live: the ProcessGroup takes SIGINT/SIGTERM
  ProgressPrinter progress(points.size(), points.size() - pending.size());
  progress.show(true);
  const bool complete =
      live ? run_live_points(pending, experiment, table, store, progress, out_dir, live_settings,
                             view_port)
           : run_offline_points(pending, experiment.divergence_speed_mps, offline_simulator_options,
                                std::min<unsigned>(jobs, std::max<std::size_t>(pending.size(), 1)),
                                {.on_done =
                                     [&](const SweepPoint& p, const SweepOutcome& o) {
                                       store.append(p, table.csv_row(p, o), table.json_row(p, o),
                                                    o.wall_time_s);
                                       progress.finished_one();
                                     },
                                 .on_tick = [&] { progress.show(); }});
  progress.end();
  const std::size_t stored = store.finalize();
  const double elapsed_s = progress.elapsed_s();
  if (!complete) {
    std::cerr << "ffteleop sweep: interrupted: " << stored << " of " << points.size()
              << " points are stored in " << store.csv_path()
              << "; run the same command again to resume" << std::endl;
    return 130;
  }
  if (!pending.empty()) {
    std::cerr << "ffteleop sweep: ran " << pending.size() << " points in "
              << format_duration(elapsed_s) << " ("
              << static_cast<long>(pending.size() / std::max(elapsed_s, 1e-9) * 60.0)
              << " runs per minute)" << std::endl;
  }
  if (shard) {
    // A shard's figures would show a part of each line: the merge draws them.
    std::cout << "results: " << store.csv_path() << "\n"
              << "results: " << store.jsonl_path() << "\n"
              << "shard " << shard_text(*shard) << ": " << stored << " points, "
              << (fs::path(out_dir) / kShardManifestFile).string() << "; merge all " << shard->n
              << " with `ffteleop sweep --merge OUT DIR...`\n";
    return 0;
  }

  SweepReportInput input;
  input.dir = out_dir;
  input.experiment = &experiment;
  input.mode = live ? "live" : "offline";
  input.command_line = lab_command_line(argc, argv);
  input.plot = vm.count("no-plot") == 0;
  report_and_print(input, &store);
  return 0;
}

}  // namespace ffteleop
