#include "lab/tune/tune_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlopt.hpp>
#include <set>
#include <thread>

#include "common/edge/config/scenario_io.hpp"
#include "common/edge/rt/realtime.hpp"
#include "lab/sweep/offline_runner.hpp"
#include "lab/sweep/progress.hpp"

namespace ffteleop {

double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

TuneRunner::TuneRunner(const TuneExperiment& tune, TuneStore& store,
                       const SimulatorOptions& options, unsigned jobs)
    : tune_(&tune),
      store_(&store),
      options_(options),
      jobs_(std::max(1U, jobs)),
      tty_(isatty(STDERR_FILENO) == 1),
      start_s_(monotonic_seconds()) {}

double TuneRunner::evaluate(std::size_t lane, const std::vector<double>& u) {
  std::unique_lock lock(mutex_);
  if (stopping_) throw nlopt::forced_stop();
  requests_[lane] = u;
  cv_.notify_all();
  cv_.wait(lock, [&] { return answers_.count(lane) > 0; });
  const std::optional<double> answer = answers_[lane];
  answers_.erase(lane);
  if (!answer) throw nlopt::forced_stop();
  return *answer;
}

void TuneRunner::lane_done(std::size_t /*lane*/) {
  const std::lock_guard lock(mutex_);
  --active_;
  cv_.notify_all();
}

tune::LaneRunner TuneRunner::lane_runner() {
  return [this](std::size_t lanes, const std::function<void(std::size_t)>& body) {
    {
      const std::lock_guard lock(mutex_);
      active_ = lanes;
      requests_.clear();
      answers_.clear();
    }
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < lanes; ++i) threads.emplace_back([&body, i] { body(i); });
    for (;;) {
      std::vector<Request> round;
      {
        std::unique_lock lock(mutex_);
        const bool ready = cv_.wait_for(lock, std::chrono::milliseconds(200), [&] {
          return active_ == 0 || (!requests_.empty() && requests_.size() == active_);
        });
        if (active_ == 0) break;
        if (ready) {
          for (const auto& [lane, u] : requests_) round.push_back({lane, u, std::nullopt});
          requests_.clear();
        }
      }
      if (round.empty()) {
        progress(false);
        continue;
      }
      std::vector<TuneTrial> out;
      bool ok = false;
      if (!stopping_) {
        try {
          ok = run_round(round, out);
        } catch (...) {
          failure_ = std::current_exception();
        }
      }
      {
        const std::lock_guard lock(mutex_);
        if (!ok) stopping_ = true;
        for (std::size_t i = 0; i < round.size(); ++i) {
          answers_[round[i].lane] = ok ? std::optional<double>(out[i].score.value) : std::nullopt;
        }
        if (ok) {
          for (TuneTrial& t : out) {
            t.number = trials_.size();
            trials_.push_back(std::move(t));
          }
        }
        cv_.notify_all();
      }
      progress(false);
    }
    for (std::thread& t : threads) t.join();
  };
}

bool TuneRunner::run_round(const std::vector<Request>& requests, std::vector<TuneTrial>& out) {
  const TuneExperiment& t = *tune_;
  const std::vector<tune::Param>& params = t.spec.params;
  std::vector<std::vector<SweepPoint>> points(requests.size());
  std::vector<std::string> invalid(requests.size());
  out.assign(requests.size(), TuneTrial{});
  const std::size_t round = rounds_++;
  std::vector<SweepPoint> pending;
  std::vector<ExplicitPoint> pending_explicit;  // the same points, for round_runner_
  std::set<std::string> pending_keys;
  for (std::size_t r = 0; r < requests.size(); ++r) {
    TuneTrial& trial = out[r];
    trial.stage = stage_;
    trial.lane = requests[r].lane;
    trial.values =
        requests[r].values ? *requests[r].values : tune::to_values(params, requests[r].u);
    trial.units = tune::to_units(params, trial.values);
    try {
      for (const std::string& c : t.spec.controllers) {
        points[r].push_back(tune_point(t, c, trial.values));
      }
    } catch (const ConfigError& error) {
      invalid[r] = error.what();
      points[r].clear();
      continue;
    }
    for (const SweepPoint& p : points[r]) {
      trial.keys.push_back(p.key);
      if (cache_.count(p.key) > 0 || pending_keys.count(p.key) > 0) {
        ++cached_;
        continue;
      }
      key_order_.push_back(p.key);
      if (const auto stored = store_->find(p)) {
        cache_[p.key] = *stored;
        ++reused_;
        continue;
      }
      pending_keys.insert(p.key);
      pending.push_back(p);
      if (round_runner_)
        pending_explicit.push_back(tune_explicit_point(t, p.controller, trial.values));
    }
  }
  if (rt::stop_requested()) {
    interrupted_ = true;
    return false;
  }
  if (!pending.empty()) {
    std::vector<const SweepPoint*> refs;
    for (const SweepPoint& p : pending) refs.push_back(&p);
    const unsigned jobs = static_cast<unsigned>(std::min<std::size_t>(jobs_, refs.size()));
    const bool complete =
        round_runner_ ? round_runner_(round, refs, pending_explicit,
                                      [&](const SweepPoint& p, const std::string& csv,
                                          const std::string& json) {
                                        cache_[p.key] = store_->append_row(p, csv, json);
                                        ++runs_;
                                      })
                      : run_offline_points(refs, t.experiment.divergence_speed_mps, options_, jobs,
                                           {.on_done =
                                                [&](const SweepPoint& p, const SweepOutcome& o) {
                                                  cache_[p.key] = store_->append(p, o);
                                                  ++runs_;
                                                },
                                            .on_tick = [&] { progress(false); }});
    if (!complete) {
      interrupted_ = true;
      return false;
    }
  }
  for (std::size_t r = 0; r < requests.size(); ++r) {
    TuneTrial& trial = out[r];
    if (!invalid[r].empty()) {
      trial.score = tune::invalid_score(t.spec, invalid[r]);
      continue;
    }
    for (const SweepPoint& p : points[r]) {
      const SweepOutcome& o = cache_.at(p.key);
      trial.runs.push_back({p.controller, o.metrics, o.diverged});
    }
    trial.score = tune::score(t.spec, trial.runs);
  }
  return true;
}

std::optional<std::vector<TuneTrial>> TuneRunner::evaluate_values(
    const std::vector<std::vector<double>>& values) {
  std::vector<Request> requests;
  for (std::size_t i = 0; i < values.size(); ++i) {
    requests.push_back({i, tune::to_units(tune_->spec.params, values[i]), values[i]});
  }
  std::vector<TuneTrial> out;
  if (!run_round(requests, out)) return std::nullopt;
  for (std::size_t i = 0; i < out.size(); ++i) out[i].number = i;
  return out;
}

const TuneTrial* TuneRunner::best() const {
  const TuneTrial* best = nullptr;
  for (const TuneTrial& t : trials_) {
    if (t.score.feasible && (best == nullptr || t.score.value < best->score.value)) best = &t;
  }
  return best;
}

std::vector<std::string> TuneRunner::keys_in_order() const { return key_order_; }

void TuneRunner::rethrow_failure() const {
  if (failure_) std::rethrow_exception(failure_);
}

void TuneRunner::progress(bool force) {
  const double now = monotonic_seconds();
  const std::size_t n = trials_.size();
  if (tty_) {
    if (!force && now - last_line_s_ < 0.2) return;
  } else {
    if (n == last_line_trials_ && !(force && n > 0)) return;
    if (!force && n - last_line_trials_ < 50 && now - last_line_s_ < 5.0) return;
  }
  last_line_s_ = now;
  last_line_trials_ = n;
  std::string text = "tune: " + std::to_string(n) + " evaluations (" + std::to_string(runs_) +
                     " runs, " + std::to_string(reused_) + " reused, " + std::to_string(cached_) +
                     " repeats)";
  if (const TuneTrial* b = best()) {
    char value[32];
    std::snprintf(value, sizeof value, "%.6g", b->score.value);
    text +=
        ", best " + std::string(value) + " at " + describe_values(tune_->spec.params, b->values);
  } else if (n > 0) {
    text += ", no feasible point yet";
  }
  text += ", " + format_duration(now - start_s_) + " elapsed";
  if (tty_) {
    std::cerr << "\r" << text << "\x1b[K" << std::flush;
  } else {
    std::cerr << text << std::endl;
  }
}

void TuneRunner::end_progress() {
  progress(true);
  if (tty_) std::cerr << "\n";
}

}  // namespace ffteleop
