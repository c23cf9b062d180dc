#include "lab/tune/tune_slurm.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "common/edge/rt/realtime.hpp"
#include "lab/sweep/shard.hpp"
#include "lab/tune/tune_store.hpp"

extern char** environ;

namespace ffteleop {

namespace fs = std::filesystem;

namespace {

std::string read_file_or_empty(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  return text.str();
}

void write_file(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, path);
}

std::string round_name(std::size_t round) {
  char name[32];
  std::snprintf(name, sizeof name, "%04zu", round);
  return name;
}

// The environment with `changes` (NAME=VALUE) in place of those names.
std::vector<std::string> environment_with(const std::vector<std::string>& changes) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    bool replaced = false;
    for (const std::string& c : changes) {
      const std::string name = c.substr(0, c.find('=') + 1);
      replaced = replaced || entry.starts_with(name);
    }
    if (!replaced) env.push_back(entry);
  }
  for (const std::string& c : changes) env.push_back(c);
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

struct Exit {
  bool interrupted = false;
  int status = 0;  // the exit status, or 128 + signal
};

// Runs argv (PATH searched) with `env`, its stdout into `stdout_path` (and
// its stderr into `stderr_path` unless empty); waits. On SIGINT/SIGTERM it
// stops the program and says so.
Exit run_program(std::vector<std::string> argv, std::vector<std::string> env,
                 const std::string& stdout_path, const std::string& stderr_path = "") {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!stderr_path.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  std::vector<char*> args = c_strings(argv), envp = c_strings(env);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(argv[0] + ": cannot run (" + std::strerror(rc) + ")");
  Exit exit;
  bool signalled = false;
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      exit.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (r < 0 && errno != EINTR) {
      throw std::runtime_error("waitpid: " + std::string(std::strerror(errno)));
    }
    if (rt::stop_requested() && !signalled) {
      kill(pid, SIGTERM);
      signalled = true;
    }
    usleep(10'000);
  }
  exit.interrupted = rt::stop_requested();
  return exit;
}

// Sleeps `seconds`, false as soon as SIGINT/SIGTERM asks to stop.
bool sleep_unless_stopped(double seconds) {
  for (double t = 0; t < seconds; t += 0.05) {
    if (rt::stop_requested()) return false;
    usleep(50'000);
  }
  return !rt::stop_requested();
}

// Until no task of `job` is in the queue: `squeue -h -j JOB -o %T` after
// 0.2 s, then 1.5 times as long each time, at most 5 s apart (`sbatch
// --wait` looks after 2 s, then 8 s, then 32 s). False: interrupted.
bool wait_for_job(const TuneSlurmSettings& s, const std::string& job, const fs::path& dir) {
  const std::string out = (dir / "squeue.out").string(), err = (dir / "squeue.err").string();
  double interval = 0.2;
  int errors = 0;
  for (;;) {
    if (!sleep_unless_stopped(interval)) return false;
    interval = std::min(5.0, interval * 1.5);
    const Exit e =
        run_program({s.squeue, "-h", "-j", job, "-o", "%T"}, environment_with({}), out, err);
    if (e.interrupted) return false;
    if (e.status == 0) {
      errors = 0;
      if (read_file_or_empty(out).find_first_not_of(" \n") == std::string::npos) return true;
      continue;
    }
    const std::string message = read_file_or_empty(err);
    // A job long finished is no longer known at all.
    if (message.find("Invalid job id") != std::string::npos) return true;
    if (++errors >= 12) {
      throw std::runtime_error("squeue -j " + job + " failed 12 times in a row: " + message);
    }
  }
}

}  // namespace

std::string default_sweep_script(const std::string& bin) {
  const fs::path script = fs::path(bin) / ".." / ".." / "deploy" / "slurm" / "sweep.sbatch";
  std::error_code ec;
  if (!fs::exists(script, ec)) return "";
  return fs::weakly_canonical(script, ec).string();
}

bool run_slurm_round(const TuneSlurmSettings& s, const TuneExperiment& t, std::size_t round,
                     const std::vector<const SweepPoint*>& pending,
                     const std::vector<ExplicitPoint>& explicit_points, const SlurmRowSink& sink) {
  const fs::path dir = fs::absolute(fs::path(s.out_dir) / "rounds" / round_name(round));
  const fs::path file = dir / "points.pbtxt";
  const std::string text = "# ffteleop tune --slurm: round " + std::to_string(round) + " of " +
                           s.file + " (" + std::to_string(pending.size()) + " points)\n" +
                           experiment_text_with_points(s.file, t.experiment.name, explicit_points);
  std::error_code ec;
  // The same round again (a rerun) keeps its shards, which resume; another
  // round's folder (the file changed) is not this one's.
  if (fs::exists(file, ec) && read_file_or_empty(file) != text) fs::remove_all(dir);
  fs::create_directories(dir);
  write_file(file, text);

  // The file must give exactly the tune's points (keys and digests).
  const Experiment e = load_experiment(file.string());
  bool same = e.points.size() == pending.size();
  for (std::size_t i = 0; same && i < pending.size(); ++i) {
    same = e.points[i].key == pending[i]->key && e.points[i].digest == pending[i]->digest;
  }
  const std::string header = SweepTable(e).csv_header();
  if (!same || header != SweepTable(t.experiment).csv_header()) {
    throw std::runtime_error(file.string() +
                             ": does not give the tune's points (keys, digests or columns)");
  }

  const std::size_t n = std::max<std::size_t>(1, std::min(s.tasks, pending.size()));
  std::vector<std::string> argv = {s.sbatch, "--parsable", "--array=0-" + std::to_string(n - 1),
                                   "--job-name=ffteleop-tune",
                                   "--output=" + (dir / "slurm-%A_%a.out").string()};
  for (const std::string& o : s.options) argv.push_back(o);
  argv.push_back(s.script);
  argv.push_back(file.string());
  argv.push_back(dir.string());
  const std::string sbatch_out = (dir / "sbatch.out").string();
  std::cerr << "ffteleop tune: round " << round << ": " << pending.size() << " runs as " << n
            << " Slurm tasks -> " << dir.string() << std::endl;
  const Exit submitted = run_program(
      argv, environment_with({"FFTELEOP_BIN=" + s.bin, "FFTELEOP_SHARDS=" + std::to_string(n)}),
      sbatch_out);
  if (submitted.interrupted) return false;
  std::string job = read_file_or_empty(sbatch_out);
  job = job.substr(0, job.find_first_of(";\n"));
  if (submitted.status != 0 || job.empty() ||
      job.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("round " + std::to_string(round) + " (" + dir.string() +
                             "): " + s.sbatch + " exited " + std::to_string(submitted.status) +
                             " without a job id (its messages are above)");
  }
  if (!wait_for_job(s, job, dir)) {
    std::cerr << "ffteleop tune: round " << round << ": interrupted while Slurm job " << job
              << " runs (it goes on: `scancel " << job << "`)" << std::endl;
    return false;
  }

  // Every point's row, shard by shard (docs/cluster.md §1's rule).
  std::map<std::string, StoredRow> rows;  // by key, the point's digest only
  std::string failed;
  std::size_t failed_tasks = 0;
  for (std::size_t k = 1; k <= n; ++k) {
    const fs::path shard = dir / ("shard-" + std::to_string(k));
    std::vector<const SweepPoint*> share = shard_points(e.points, ShardSpec{k, n});
    StoredResults stored = read_stored_results(shard.string(), header);
    std::map<std::string, StoredRow*> by_key;
    for (StoredRow& r : stored.rows) by_key[r.key] = &r;
    std::size_t missing = 0;
    for (const SweepPoint* p : share) {
      const auto it = by_key.find(p->key);
      if (it == by_key.end() || it->second->digest != p->digest) {
        ++missing;
      } else {
        rows[p->key] = std::move(*it->second);
      }
    }
    if (missing > 0) {
      ++failed_tasks;
      failed += "\n  task " + std::to_string(k - 1) + " (shard " + std::to_string(k) + "/" +
                std::to_string(n) + ", " + shard.string() + "): " + std::to_string(missing) +
                " of its " + std::to_string(share.size()) + " runs have no row; log " +
                (dir / ("slurm-" + job + "_" + std::to_string(k - 1) + ".out")).string();
    }
  }
  if (failed_tasks > 0) {
    throw std::runtime_error(
        "round " + std::to_string(round) + " (" + dir.string() + "): Slurm job " + job + ": " +
        std::to_string(failed_tasks) + " of " + std::to_string(n) + " tasks failed" + failed +
        "\nrun the same command again to resume (the finished shards and every stored run "
        "are kept)");
  }
  for (const SweepPoint* p : pending) {
    const StoredRow& row = rows.at(p->key);
    sink(*p, row.csv, row.json);
  }
  return true;
}

}  // namespace ffteleop
