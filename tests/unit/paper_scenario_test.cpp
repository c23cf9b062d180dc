// The paper scenario (60 s) against the reference values of docs/model.md §7
// (literal configuration), and the claim table it gives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>

#include "common/core/metrics/claims.hpp"
#include "common/core/sim/simulator.hpp"

namespace ffteleop {
namespace {

struct Reference {
  double rise_time_s;
  double max_velocity_after_puncture_mps;
  double puncture_overshoot_mps;
  std::optional<double> collision_settling_s;
  double collision_settling_20_s;
  double impact_force_n;
  double peak_contact_force_n;
  double final_measured_force_n;
  double control_tv_n;
  double max_abs_fc_dot_nps;
};

// docs/model.md §7, "Reference values, literal configuration".
const std::map<std::string, Reference> kReference = {
    {"direct", {1.49, 2.77e-3, 1.77e-3, 35.0, 21.1, 8.65e-3, 17.6e-3, 4.85e-3, 16.3e-3, 121e-3}},
    {"backstepping",
     {2.21, 2.42e-3, 1.42e-3, std::nullopt, 44.9, 10.53e-3, 20.8e-3, 17.6e-3, 91.5e-3, 54e-3}},
    {"tuning",
     {2.21, 2.41e-3, 1.41e-3, std::nullopt, 44.9, 10.55e-3, 20.7e-3, 18.0e-3, 92.3e-3, 54e-3}},
};

// "Within a few percent": 3 %, and the reference's own rounding (3 significant digits).
void expect_close(const char* name, const std::optional<double>& got, double want) {
  ASSERT_TRUE(got.has_value()) << name << " missing";
  EXPECT_NEAR(*got, want, 0.03 * std::abs(want)) << name;
}

class PaperScenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Scenario scenario;  // the literal reference configuration
    for (const auto& [kind, ref] : kReference) {
      results_[kind] = Simulator(scenario, kind).run().metrics;
    }
  }
  static std::map<std::string, Metrics> results_;
};
std::map<std::string, Metrics> PaperScenario::results_;

TEST_F(PaperScenario, EachControllerRunsSixtySecondsFiniteAndBounded) {
  for (const auto& [kind, m] : results_) {
    EXPECT_TRUE(m.finite) << kind;
    EXPECT_NEAR(m.duration_s, 60.0, 1e-9);
    EXPECT_LT(m.max_abs_fc_n, 0.05) << kind;  // far inside the 1 N limit
  }
}

TEST_F(PaperScenario, MetricsMatchTheReferenceValues) {
  for (const auto& [kind, ref] : kReference) {
    SCOPED_TRACE(kind);
    const Metrics& m = results_.at(kind);
    expect_close("rise_time_s", m.rise_time_s, ref.rise_time_s);
    expect_close("max velocity after puncture", m.max_velocity_after_puncture_mps,
                 ref.max_velocity_after_puncture_mps);
    expect_close("puncture_overshoot_mps", m.puncture_overshoot_mps, ref.puncture_overshoot_mps);
    if (ref.collision_settling_s) {
      expect_close("collision_settling_s", m.collision_settling_s, *ref.collision_settling_s);
    } else {
      EXPECT_FALSE(m.collision_settling_s.has_value()) << "reference: not settled";
    }
    expect_close("collision_settling_20_s", m.collision_settling_20_s, ref.collision_settling_20_s);
    expect_close("impact_force_n", m.impact_force_n, ref.impact_force_n);
    expect_close("peak_contact_force_n", m.peak_contact_force_n, ref.peak_contact_force_n);
    expect_close("final Fm", m.final_measured_force_n, ref.final_measured_force_n);
    expect_close("control_tv_n", m.control_tv_n, ref.control_tv_n);
    expect_close("max_abs_fc_dot_nps", m.max_abs_fc_dot_nps, ref.max_abs_fc_dot_nps);
  }
}

TEST_F(PaperScenario, ClaimTableIsHonestAboutTheLiteralConfiguration) {
  ControllerMetrics m;
  for (const auto& [name, metrics] : results_) m.put(name, metrics);
  const std::vector<ClaimCheck> claims = check_claims(m);
  std::printf("%-48s %-22s %-10s %s\n", "claim", "paper", "measured", "verdict");
  for (const ClaimCheck& c : claims) {
    char measured[32] = "n/a";
    if (c.measured) std::snprintf(measured, sizeof measured, "%.3f", *c.measured);
    std::printf("%-48s %-22s %-10s %s\n", c.claim.c_str(), c.paper.c_str(), measured,
                std::string(verdict_name(c.verdict)).c_str());
  }
  // The reference study's findings (docs/model.md §7): TF and over-parameterized agree
  // within 0.1 %; the overshoot drops to ~0.80 of direct force; B and C never settle.
  ASSERT_EQ(claims.size(), 9u);
  EXPECT_NEAR(*claims[1].measured, 0.80, 0.03);
  EXPECT_EQ(claims[1].verdict, ClaimVerdict::kDirectionOnly);
  EXPECT_NEAR(*claims[2].measured, 1.0, 0.01);
  EXPECT_EQ(claims[2].verdict, ClaimVerdict::kNotReproduced);
  EXPECT_EQ(claims[3].verdict, ClaimVerdict::kNotReproduced);  // C never settles, A does
  EXPECT_FALSE(claims[3].measured.has_value());
  EXPECT_EQ(claims[5].verdict, ClaimVerdict::kNotReproduced);  // impact force is higher
  EXPECT_EQ(claims[0].verdict, ClaimVerdict::kNotReproduced);  // C rises slower than A
}

TEST(PaperCalibrated, ReproducesTheReferenceStudysCalibratedFigures) {
  Scenario s;
  s.backstepping.beta_eps = 1e4;
  s.backstepping.beta_alpha = 1e4;
  const Metrics b = Simulator(s, "backstepping").run().metrics;
  const Metrics c = Simulator(s, "tuning").run().metrics;
  // docs/model.md §7 "A calibrated configuration".
  expect_close("B overshoot", b.puncture_overshoot_mps, 1.649e-3);
  expect_close("C overshoot", c.puncture_overshoot_mps, 1.536e-3);
  expect_close("B settling", b.collision_settling_s, 4.82);
  expect_close("C settling", c.collision_settling_s, 2.30);
  expect_close("B impact", b.impact_force_n, 10.65e-3);
  expect_close("C impact", c.impact_force_n, 8.40e-3);
  expect_close("B rise", b.rise_time_s, 2.26);
  expect_close("C rise", c.rise_time_s, 2.21);
}

class RowCollector final : public TraceObserver {
 public:
  void on_start(std::span<const DiagnosticSpec> specs) override {
    for (const DiagnosticSpec& d : specs) names.emplace_back(d.name);
  }
  void on_row(const TraceRow& r) override {
    for (double v : r.diagnostics) rows.push_back(v);
    const double values[] = {r.t_s,
                             r.slave.position_m,
                             r.slave.velocity_mps,
                             r.slave.measured_force_n,
                             r.slave.control_force_n,
                             r.slave.desired.force_n,
                             r.applied_command.force_n};
    for (double v : values) rows.push_back(v);
  }
  std::vector<double> rows;
  std::vector<std::string> names;
};

TEST(Determinism, TwoRunsGiveBitIdenticalTraces) {
  Scenario s;
  s.simulation.duration_s = 20.0;
  for (const char* kind : {"direct", "tuning"}) {
    RowCollector first, second;
    Simulator(s, kind).run(&first);
    Simulator(s, kind).run(&second);
    ASSERT_EQ(first.rows.size(), second.rows.size());
    EXPECT_EQ(first.names, second.names);
    EXPECT_EQ(
        std::memcmp(first.rows.data(), second.rows.data(), first.rows.size() * sizeof(double)), 0);
  }
}

TEST(ExactDerivatives, MakeTheOperatorLoopUnstableAsReferenceSaysForTuning) {
  // docs/model.md §7 #5: with exact derivatives the loop is unstable (~150 mm/s).
  Scenario s;
  s.command_filter.mode = CommandFilterMode::kExact;
  const Metrics m = Simulator(s, "tuning").run().metrics;
  const double peak = m.max_velocity_after_puncture_mps.value_or(0.0);
  EXPECT_TRUE(!m.finite || peak > 0.02 || !m.contact_time_s) << "peak " << peak;
}

}  // namespace
}  // namespace ffteleop
