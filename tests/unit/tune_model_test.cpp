// The pure parts of `ffteleop tune` (lab/tune/tune_model, tune_search;
// docs/tuning.md): the [0, 1] mapping (linear, log, integer), objective terms,
// the claims distance, penalties, the Pareto front, the sensitivity points,
// the local starts and the NLopt search on analytic functions.
#include "lab/tune/tune_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlopt.hpp>

#include "common/core/control/controller_registry.hpp"
#include "lab/tune/tune_search.hpp"

namespace ffteleop::tune {
namespace {

Param linear(double from, double to) {
  Param p;
  p.path = "x";
  p.from = from;
  p.to = to;
  return p;
}

TEST(TuneSpace, LinearMapsEndsAndMiddle) {
  const Param p = linear(1, 3);
  EXPECT_EQ(to_value(p, 0.0), 1.0);
  EXPECT_EQ(to_value(p, 1.0), 3.0);
  EXPECT_EQ(to_value(p, 0.35), 1.7);
  EXPECT_EQ(to_value(p, -1.0), 1.0);  // clamped
  EXPECT_EQ(to_value(p, 2.0), 3.0);
  EXPECT_DOUBLE_EQ(to_unit(p, 1.7), 0.35);
  EXPECT_EQ(to_unit(p, 10.0), 1.0);
}

TEST(TuneSpace, LogMapsGeometrically) {
  Param p = linear(0.01, 100);
  p.scale = Scale::kLog;
  EXPECT_DOUBLE_EQ(to_value(p, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(to_value(p, 0.25), 0.1);
  EXPECT_DOUBLE_EQ(to_unit(p, 10.0), 0.75);
  EXPECT_EQ(to_value(p, 1.0), 100.0);
}

TEST(TuneSpace, IntegerRoundsAndValuesRoundToTenDigits) {
  Param p = linear(1, 10);
  p.integer = true;
  EXPECT_EQ(to_value(p, 0.5), 6.0);  // 5.5 rounds away from zero
  EXPECT_EQ(to_value(p, 0.1), 2.0);  // 1.9
  Param q = linear(0, 1);
  EXPECT_EQ(to_value(q, 1.0 / 3.0), 0.3333333333);
  EXPECT_EQ(round_significant(123456.78901234), 123456.789);
  // A rounded value maps back onto itself (keys read back exactly).
  for (double u = 0; u <= 1; u += 0.0625) {
    const double v = to_value(q, u);
    EXPECT_EQ(to_value(q, to_unit(q, v)), v);
  }
}

Metrics with(double rise, double overshoot, double settling, double impact, double tv) {
  Metrics m;
  m.rise_time_s = rise;
  m.puncture_overshoot_mps = overshoot;
  m.collision_settling_s = settling;
  m.contact_time_s = 10.0;
  m.impact_force_n = impact;
  m.control_tv_n = tv;
  return m;
}

ControllerMetrics paper_like(double c_rise) {
  ControllerMetrics m;
  m.put(controller_for_role("A")->name, with(2.0, 1.0, 1.0, 1.0, 1.0));
  m.put(controller_for_role("B")->name, with(2.0, 2.0 / 3.0, 1.0 / 3.0, 0.4, 1.0));
  m.put(controller_for_role("C")->name, with(c_rise, 0.5, 0.1, 0.4, 1.0));
  return m;
}

TEST(TuneClaims, PaperFiguresGiveZeroDistance) {
  const ControllerMetrics m = paper_like(1.5);
  const auto d = claim_distances(m);
  ASSERT_EQ(d.size(), 9u);
  for (const ClaimDistance& c : d) {
    EXPECT_NEAR(c.distance, 0.0, 1e-12) << c.claim;
    EXPECT_FALSE(c.missing);
  }
  EXPECT_NEAR(claims_distance(m), 0.0, 1e-12);
}

TEST(TuneClaims, RiseTimeAndRoughnessDistances) {
  // C rises in 1.8 s, still faster than A and B (2 s): |1.8 − 1.5| / 1.5.
  EXPECT_NEAR(claims_distance(paper_like(1.8)), 0.2, 1e-12);
  // 2.4 s: 0.9 / 1.5 off the figure, and 0.4 / 1.5 slower than the baselines.
  EXPECT_NEAR(claims_distance(paper_like(2.4)), (0.9 + 0.4) / 1.5, 1e-12);
  // A rougher C: the smoothness claims count what exceeds 1 only.
  ControllerMetrics m = paper_like(1.5);
  m.put(controller_for_role("C")->name, with(1.5, 0.5, 0.1, 0.4, 1.5));
  EXPECT_NEAR(claims_distance(m), 1.0, 1e-12);  // 0.5 against A and 0.5 against B
  m.put(controller_for_role("C")->name, with(1.5, 0.5, 0.1, 0.4, 0.5));
  EXPECT_NEAR(claims_distance(m), 0.0, 1e-12);  // smoother is no distance
}

TEST(TuneClaims, NeverSettlingIsThePenalty) {
  ControllerMetrics m = paper_like(1.5);
  Metrics c = with(1.5, 0.5, 0.1, 0.4, 1.0);
  c.collision_settling_s.reset();  // C never settles: both settling claims n/a
  m.put(controller_for_role("C")->name, c);
  const auto d = claim_distances(m);
  EXPECT_TRUE(d[3].missing);
  EXPECT_TRUE(d[4].missing);
  EXPECT_NEAR(claims_distance(m), 2 * kMissingClaimPenalty, 1e-12);
  // A baseline that never settles while C does: as if the ratio were 0.
  m = paper_like(1.5);
  Metrics a = with(2.0, 1.0, 1.0, 1.0, 1.0);
  a.collision_settling_s.reset();
  m.put(controller_for_role("A")->name, a);
  EXPECT_NEAR(claims_distance(m), 0.1, 1e-12);
}

std::vector<RunResult> runs(double a, double b) {
  std::vector<RunResult> r(2);
  r[0].controller = "direct";
  r[0].metrics.duration_s = a;
  r[1].controller = "tuning";
  r[1].metrics.duration_s = b;
  return r;
}

TEST(TuneObjective, TermsMeanOverControllersOrOne) {
  Term t;
  t.metric = "duration_s";
  t.weight = 2.0;
  EXPECT_DOUBLE_EQ(term_value(t, runs(1, 3)), 4.0);  // mean of 2 and 6
  t.controller = "tuning";
  EXPECT_DOUBLE_EQ(term_value(t, runs(1, 3)), 6.0);
  t.target = 1.7;
  EXPECT_DOUBLE_EQ(term_value(t, runs(1, 3)), 2.0 * 1.3 * 1.3);
  // A metric the run has not: the penalty, or the stated `missing` value.
  Term rise;
  rise.metric = "rise_time_s";
  rise.weight = -0.5;
  EXPECT_DOUBLE_EQ(term_value(rise, runs(1, 3)), kMissingTermPenalty * 0.5);
  rise.missing = 4.0;
  EXPECT_DOUBLE_EQ(term_value(rise, runs(1, 3)), -2.0);
}

TuneSpec one_term_spec() {
  TuneSpec spec;
  Objective o;
  Term t;
  t.metric = "duration_s";
  o.terms.push_back(t);
  spec.objectives.push_back(o);
  spec.controllers = {"direct", "tuning"};
  return spec;
}

TEST(TuneObjective, DivergenceAndConstraintsArePenalized) {
  TuneSpec spec = one_term_spec();
  Score s = score(spec, runs(1, 3));
  EXPECT_TRUE(s.feasible);
  EXPECT_DOUBLE_EQ(s.value, 2.0);
  auto diverged = runs(1, 3);
  diverged[1].diverged = true;
  s = score(spec, diverged);
  EXPECT_FALSE(s.feasible);
  EXPECT_DOUBLE_EQ(s.value, kInfeasiblePenalty * 2.0);
  EXPECT_NE(s.why.find("tuning diverged"), std::string::npos);
  EXPECT_DOUBLE_EQ(s.objectives[0], 2.0);  // the objective itself is still reported

  Constraint c;
  c.metric = "duration_s";
  c.max = 2.0;  // tuning's 3 is 50 % over
  spec.constraints.push_back(c);
  s = score(spec, runs(1, 3));
  EXPECT_FALSE(s.feasible);
  EXPECT_DOUBLE_EQ(s.violation, 0.5);
  EXPECT_DOUBLE_EQ(s.value, kInfeasiblePenalty * 1.5);
  spec.constraints[0].controller = "direct";  // only direct's 1 is checked
  EXPECT_TRUE(score(spec, runs(1, 3)).feasible);
  spec.constraints[0] = Constraint{"rise_time_s", std::nullopt, std::nullopt, 0.5};
  s = score(spec, runs(1, 3));
  EXPECT_DOUBLE_EQ(s.violation, 2.0);  // neither run has a rise time
  EXPECT_GT(invalid_score(spec, "x").value, s.value);
}

TEST(TuneObjective, TwoObjectivesScalarizedByWeight) {
  TuneSpec spec = one_term_spec();
  Objective second;
  Term t;
  t.metric = "duration_s";
  t.controller = "direct";
  second.terms.push_back(t);
  second.weight = 0.0;
  spec.objectives.push_back(second);
  Score s = score(spec, runs(1, 3));
  ASSERT_EQ(s.objectives.size(), 2u);
  EXPECT_DOUBLE_EQ(s.objectives[1], 1.0);
  EXPECT_DOUBLE_EQ(s.value, 2.0);
  spec.objectives[1].weight = 3.0;
  EXPECT_DOUBLE_EQ(score(spec, runs(1, 3)).value, 5.0);
}

TEST(TunePareto, NonDominatedSortedByFirst) {
  const double nan = std::nan("");
  const std::vector<std::vector<double>> pts = {{3, 1}, {1, 3},     {2, 2}, {2, 3},
                                                {4, 4}, {nan, nan}, {1, 3}, {0.5, 5}};
  const std::vector<std::size_t> front = pareto_front(pts);
  EXPECT_EQ(front, (std::vector<std::size_t>{7, 1, 2, 0}));
}

TEST(TuneSensitivity, TenPercentEachWayClamped) {
  Param a = linear(1, 3);
  Param b = linear(0, 100);
  b.integer = true;
  const auto points = sensitivity_points({a, b}, {2.9, 15});
  ASSERT_EQ(points.size(), 4u);
  EXPECT_DOUBLE_EQ(points[0].value, 2.61);
  EXPECT_FALSE(points[0].clamped);
  EXPECT_EQ(points[1].value, 3.0);  // 3.19 clamped to `to`
  EXPECT_TRUE(points[1].clamped);
  EXPECT_EQ(points[2].value, 14.0);  // 13.5 rounded
  EXPECT_EQ(points[3].value, 17.0);  // 16.5 rounded
  EXPECT_EQ(points[3].values, (std::vector<double>{2.9, 17.0}));
}

TEST(TuneStarts, BestDistinctPoints) {
  const std::vector<std::vector<double>> u = {{0.5}, {0.51}, {0.9}, {0.1}, {0.52}};
  const std::vector<double> v = {1.0, 0.5, 3.0, 2.0, 0.5};
  // 1 (0.5) first; 4 ties with it but is within 0.05; 0 too; then 3, then 2.
  EXPECT_EQ(distinct_best(u, v, 3, 0.05), (std::vector<std::size_t>{1, 3, 2}));
  EXPECT_EQ(distinct_best(u, v, 1, 0.05), (std::vector<std::size_t>{1}));
}

// An evaluator of an analytic function, lanes run one after another.
class Analytic : public TrialEvaluator {
 public:
  explicit Analytic(std::function<double(const std::vector<double>&)> f) : f_(std::move(f)) {}
  double evaluate(std::size_t lane, const std::vector<double>& u) override {
    calls.push_back({lane, u});
    return f_(u);
  }
  void lane_done(std::size_t) override {}
  std::vector<std::pair<std::size_t, std::vector<double>>> calls;

 private:
  std::function<double(const std::vector<double>&)> f_;
};

const LaneRunner kSequential = [](std::size_t n, const std::function<void(std::size_t)>& body) {
  for (std::size_t i = 0; i < n; ++i) body(i);
};

double bowl(const std::vector<double>& u) {
  return (u[0] - 0.3) * (u[0] - 0.3) + 2 * (u[1] - 0.8) * (u[1] - 0.8);
}

TEST(TuneSearch, FindsTheMinimumOfABowl) {
  for (const char* global : {"GN_CRS2_LM", "GN_ISRES", "GN_DIRECT_L"}) {
    for (const char* local : {"LN_BOBYQA", "LN_SBPLX"}) {
      SearchSettings s;
      s.global = global;
      s.local = local;
      s.global_evaluations = 60;
      s.local_evaluations = 80;
      s.starts = 2;
      s.tolerance = 1e-7;
      Analytic f(bowl);
      const SearchSummary out = run_search(s, {0.5, 0.5}, f, kSequential);
      EXPECT_FALSE(out.stopped);
      ASSERT_EQ(out.local.size(), 2u) << global << " " << local;
      ASSERT_EQ(out.global.size(), 1u);
      double best = out.global[0].best_value;
      std::vector<double> at = out.global[0].best;
      for (const LaneSummary& l : out.local) {
        if (l.best_value < best) {
          best = l.best_value;
          at = l.best;
        }
      }
      EXPECT_NEAR(at[0], 0.3, 1e-3) << global << " " << local;
      EXPECT_NEAR(at[1], 0.8, 1e-3) << global << " " << local;
      EXPECT_EQ(f.calls.front().second, (std::vector<double>{0.5, 0.5}));  // the base first
      EXPECT_LE(f.calls.size(), 60u + 2 * 80u);
    }
  }
}

TEST(TuneSearch, SameSeedSameCallsAndBudgetCap) {
  SearchSettings s;
  s.global_evaluations = 40;
  s.local_evaluations = 30;
  s.starts = 3;
  Analytic a(bowl), b(bowl), c(bowl);
  run_search(s, {0.5, 0.5}, a, kSequential);
  run_search(s, {0.5, 0.5}, b, kSequential);
  EXPECT_EQ(a.calls, b.calls);
  s.seed = 2;
  run_search(s, {0.5, 0.5}, c, kSequential);
  EXPECT_NE(a.calls, c.calls);
  // --max-evaluations: the global stage first, the local searches share the rest.
  s.max_evaluations = 55;
  Analytic d(bowl);
  const SearchSummary out = run_search(s, {0.5, 0.5}, d, kSequential);
  EXPECT_EQ(out.global[0].evaluations, 40);
  EXPECT_LE(d.calls.size(), 55u);
  EXPECT_EQ(budget(s, 3).local_each, 5);
}

TEST(TuneSearch, GlobalLanesShareTheBudget) {
  SearchSettings s;
  s.global_evaluations = 41;
  s.global_lanes = 3;
  s.local = "none";
  Analytic f(bowl);
  const SearchSummary out = run_search(s, {0.5, 0.5}, f, kSequential);
  ASSERT_EQ(out.global.size(), 3u);
  EXPECT_EQ(out.global[0].evaluations, 1 + 14);  // the base point, then 40 / 3 rounded up
  EXPECT_EQ(out.global[1].evaluations, 13);
  EXPECT_EQ(out.global[2].evaluations, 13);
  EXPECT_EQ(f.calls.size(), 41u);
  // Each lane starts at the base (x0), then draws points from its own seed.
  EXPECT_NE(f.calls[16].second, f.calls[29].second);
  EXPECT_EQ(f.calls[15].first, 1u);
}

TEST(TuneSearch, AForcedStopEndsEveryLane) {
  SearchSettings s;
  s.global_evaluations = 50;
  std::size_t n = 0;
  // From the 10th call on, every answer is a stop (as the command's evaluator
  // gives once interrupted: NLopt may ask a few more before it stops).
  Analytic f([&](const std::vector<double>& u) {
    if (++n >= 10) throw nlopt::forced_stop();
    return bowl(u);
  });
  const SearchSummary out = run_search(s, {0.5, 0.5}, f, kSequential);
  EXPECT_TRUE(out.stopped);
  EXPECT_TRUE(out.local.empty());
  EXPECT_EQ(out.global[0].evaluations, 9);
  EXPECT_EQ(out.global[0].result, "FORCED_STOP");
}

}  // namespace
}  // namespace ffteleop::tune
