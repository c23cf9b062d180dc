#include "lab/tune/tune_search.hpp"

#include <algorithm>
#include <limits>
#include <mutex>
#include <nlopt.hpp>

namespace ffteleop::tune {

const std::vector<std::string>& global_algorithms() {
  static const std::vector<std::string> names = {
      "GN_CRS2_LM",       "GN_ISRES",           "GN_ESCH",
      "GN_DIRECT",        "GN_DIRECT_L",        "GN_DIRECT_L_RAND",
      "GN_DIRECT_NOSCAL", "GN_DIRECT_L_NOSCAL", "GN_DIRECT_L_RAND_NOSCAL",
      "GN_ORIG_DIRECT",   "GN_ORIG_DIRECT_L"};
  return names;
}

// Deterministic local algorithms only (LN_PRAXIS draws random numbers).
const std::vector<std::string>& local_algorithms() {
  static const std::vector<std::string> names = {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD",
                                                 "LN_COBYLA"};
  return names;
}

Budget budget(const SearchSettings& s, std::size_t starts) {
  Budget b;
  const long long cap = s.max_evaluations ? *s.max_evaluations : std::numeric_limits<int>::max();
  b.global =
      static_cast<int>(std::min<long long>(s.global == "none" ? 1 : s.global_evaluations, cap));
  b.global = std::max(b.global, 1);
  const long long left = std::max(0LL, cap - b.global);
  if (s.local != "none" && starts > 0) {
    b.local_each = static_cast<int>(
        std::min<long long>(s.local_evaluations, left / static_cast<long long>(starts)));
  }
  return b;
}

namespace {

std::string result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "MAXTIME_REACHED";
    case nlopt::FAILURE:
      return "FAILURE";
    case nlopt::INVALID_ARGS:
      return "INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED:
      return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP:
      return "FORCED_STOP";
    default:
      return "?";
  }
}

nlopt::algorithm algorithm_of(const std::string& name) {
  return static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(name.c_str()));
}

// One lane's objective: the evaluator's value, the lane's history and best.
struct LaneContext {
  TrialEvaluator* evaluator;
  std::size_t lane;
  LaneSummary* summary;
  std::vector<std::vector<double>>* history_u = nullptr;  // global stage only
  std::vector<double>* history_value = nullptr;
  int limit = 0;  // evaluations this lane may still ask (NLopt may overshoot by a few)
};

double call(LaneContext& c, const std::vector<double>& u) {
  if (c.summary->evaluations >= c.limit) throw nlopt::forced_stop();
  const double value = c.evaluator->evaluate(c.lane, u);
  ++c.summary->evaluations;
  if (c.history_u != nullptr) {
    c.history_u->push_back(u);
    c.history_value->push_back(value);
  }
  if (c.summary->evaluations == 1 || value < c.summary->best_value) {
    c.summary->best_value = value;
    c.summary->best = u;
  }
  return value;
}

double objective(const std::vector<double>& u, std::vector<double>& /*grad*/, void* data) {
  return call(*static_cast<LaneContext*>(data), u);
}

// Runs `algorithm` from `start`; returns false when stopped by the evaluator
// (or its own limit, which is not a stop of the search).
bool optimize(const std::string& algorithm, std::vector<double> start, int maxeval,
              double tolerance, LaneContext& c, bool& stopped) {
  const std::size_t n = start.size();
  nlopt::opt opt(algorithm_of(algorithm), static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(maxeval);
  opt.set_xtol_abs(tolerance);
  if (algorithm.starts_with("LN_")) opt.set_initial_step(0.1);
  opt.set_min_objective(objective, &c);
  c.limit = c.summary->evaluations + maxeval;
  double f = 0.0;
  try {
    c.summary->result = result_name(opt.optimize(start, f));
  } catch (const nlopt::forced_stop&) {
    if (c.summary->evaluations >= c.limit) {
      c.summary->result = "MAXEVAL_REACHED";
    } else {
      c.summary->result = "FORCED_STOP";
      stopped = true;
    }
  } catch (const nlopt::roundoff_limited&) {
    c.summary->result = "ROUNDOFF_LIMITED";
  } catch (const std::exception& e) {
    c.summary->result = std::string("FAILURE: ") + e.what();
  }
  return !stopped;
}

}  // namespace

SearchSummary run_search(const SearchSettings& s, const std::vector<double>& base_u,
                         TrialEvaluator& evaluator, const LaneRunner& lanes) {
  SearchSummary out;
  std::mutex stopped_mutex;  // lanes may run concurrently
  const auto mark_stopped = [&] {
    const std::lock_guard lock(stopped_mutex);
    out.stopped = true;
  };
  const Budget first = budget(s, 0);
  // The global stage: lane 0 asks the base point first; the rest of the
  // budget is shared by the lanes (each its own NLopt run and seed).
  const std::size_t global_lanes =
      s.global == "none" ? 1
                         : std::clamp<std::size_t>(static_cast<std::size_t>(s.global_lanes), 1,
                                                   static_cast<std::size_t>(first.global));
  const int rest = first.global - 1;
  std::vector<std::vector<std::vector<double>>> history_u(global_lanes);
  std::vector<std::vector<double>> history_value(global_lanes);
  out.global.resize(global_lanes);
  for (LaneSummary& l : out.global) {
    l.algorithm = s.global;
    l.start = base_u;
  }
  lanes(global_lanes, [&](std::size_t lane) {
    nlopt::srand(s.seed + lane);
    LaneContext c{&evaluator, lane, &out.global[lane], &history_u[lane], &history_value[lane]};
    bool stopped = false;
    if (lane == 0) {
      try {
        c.limit = 1;
        call(c, base_u);  // the base point first: the reference value
        out.global[0].result = "BASE";
      } catch (const nlopt::forced_stop&) {
        stopped = true;
      }
    }
    const int share = rest / static_cast<int>(global_lanes) +
                      (static_cast<int>(lane) < rest % static_cast<int>(global_lanes) ? 1 : 0);
    if (!stopped && s.global != "none" && share > 0) {
      optimize(s.global, base_u, share, s.tolerance, c, stopped);
    }
    if (stopped) mark_stopped();
    evaluator.lane_done(lane);
  });
  if (out.stopped || s.local == "none" || s.starts <= 0) return out;

  std::vector<std::vector<double>> all_u;
  std::vector<double> all_value;
  for (std::size_t lane = 0; lane < global_lanes; ++lane) {  // lane order: deterministic
    all_u.insert(all_u.end(), history_u[lane].begin(), history_u[lane].end());
    all_value.insert(all_value.end(), history_value[lane].begin(), history_value[lane].end());
  }
  const std::vector<std::size_t> picks =
      distinct_best(all_u, all_value, static_cast<std::size_t>(s.starts), kStartSeparation);
  const Budget b = budget(s, picks.size());
  if (b.local_each <= 0) return out;
  out.local.resize(picks.size());
  for (std::size_t i = 0; i < picks.size(); ++i) {
    out.local[i].algorithm = s.local;
    out.local[i].start = all_u[picks[i]];
  }
  lanes(picks.size(), [&](std::size_t lane) {
    nlopt::srand(s.seed + 1000 + lane);
    LaneContext c{&evaluator, lane, &out.local[lane]};
    bool stopped = false;
    optimize(s.local, out.local[lane].start, b.local_each, s.tolerance, c, stopped);
    if (stopped) mark_stopped();
    evaluator.lane_done(lane);
  });
  return out;
}

}  // namespace ffteleop::tune
