// The reference lattice's vector kernels (SSE2 pairs, AVX2 quads chosen at
// run time) must compute exactly what the scalar loops of 0.8.0 computed:
// the same operations in the same order, so every offline result keeps its
// digits (docs/performance.md, "Offline simulation"). Equality here is exact.
#include <gtest/gtest.h>

#include <random>

#include "common/core/control/rbf_network.hpp"
#include "common/core/scenario/scenario.hpp"
#include "common/core/sim/simulator.hpp"
#include "common/edge/config/scenario_io.hpp"

namespace ffteleop {
namespace {

const RbfLatticeParams kEps = BacksteppingParams{}.rbf_eps;
const RbfLatticeParams kAlpha = BacksteppingParams{}.rbf_alpha;

RbfLattice::Input random_point(std::mt19937_64& rng, const RbfLatticeParams& p) {
  RbfLattice::Input q;
  for (int k = 0; k < 3; ++k) {
    const double span = p.axes[k].max - p.axes[k].min;
    std::uniform_real_distribution<double> u(p.axes[k].min - 0.3 * span,
                                             p.axes[k].max + 0.3 * span);
    q[k] = u(rng);
  }
  return q;
}

Eigen::VectorXd random_weights(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> g(0.0, 1e-3);
  Eigen::VectorXd w(n);
  for (int i = 0; i < n; ++i) w[i] = g(rng);
  return w;
}

// 0.8.0's scalar kernels, verbatim in their order of operations.
RbfContraction scalar_contract(const RbfFeatures& f, const Eigen::VectorXd& w, int n0, int n1,
                               int n2) {
  const auto &a = f.axis_value[0], &b = f.axis_value[1], &c = f.axis_value[2];
  const auto &da = f.axis_derivative[0], &db = f.axis_derivative[1], &dc = f.axis_derivative[2];
  RbfContraction r;
  for (int i0 = 0; i0 < n0; ++i0) {
    double bc = 0.0, b_dc = 0.0, db_c = 0.0;
    for (int i1 = 0; i1 < n1; ++i1) {
      double cw = 0.0, dcw = 0.0;
      for (int i2 = 0; i2 < n2; ++i2) {
        const double wi = w[(i0 * n1 + i1) * n2 + i2];
        cw += c[i2] * wi;
        dcw += dc[i2] * wi;
      }
      bc += b[i1] * cw;
      b_dc += b[i1] * dcw;
      db_c += db[i1] * cw;
    }
    r.value += a[i0] * bc;
    r.gradient[0] += da[i0] * bc;
    r.gradient[1] += a[i0] * db_c;
    r.gradient[2] += a[i0] * b_dc;
  }
  return r;
}

double scalar_dot(const RbfFeatures& f, const Eigen::VectorXd& w, int n0, int n1, int n2) {
  const auto &a = f.axis_value[0], &b = f.axis_value[1], &c = f.axis_value[2];
  double sum = 0.0;
  for (int i0 = 0; i0 < n0; ++i0) {
    double bc = 0.0;
    for (int i1 = 0; i1 < n1; ++i1) {
      double cw = 0.0;
      for (int i2 = 0; i2 < n2; ++i2) cw += c[i2] * w[(i0 * n1 + i1) * n2 + i2];
      bc += b[i1] * cw;
    }
    sum += a[i0] * bc;
  }
  return sum;
}

Eigen::VectorXd scalar_scaled_phi_minus(const RbfFeatures& f, double gain, double decay,
                                        const Eigen::VectorXd& w, int n0, int n1, int n2) {
  const auto &a = f.axis_value[0], &b = f.axis_value[1], &c = f.axis_value[2];
  Eigen::VectorXd out(w.size());
  for (int i0 = 0; i0 < n0; ++i0) {
    const double ga = gain * a[i0];
    for (int i1 = 0; i1 < n1; ++i1) {
      const double gab = ga * b[i1];
      for (int i2 = 0; i2 < n2; ++i2) {
        const int i = (i0 * n1 + i1) * n2 + i2;
        out[i] = gab * c[i2] - decay * w[i];
      }
    }
  }
  return out;
}

TEST(RbfExactness, ReferenceKernelsEqualTheScalarLoopsBitForBit) {
  const RbfLattice lattice(kEps);
  ASSERT_EQ(lattice.size(), 63);
  RbfFeatures f = lattice.make_features();
  std::mt19937_64 rng(2026);
  for (int trial = 0; trial < 2000; ++trial) {
    lattice.evaluate(random_point(rng, kEps), f);
    const Eigen::VectorXd w = random_weights(rng, lattice.size());
    const RbfContraction got = lattice.contract(f, w);
    const RbfContraction want = scalar_contract(f, w, 7, 3, 3);
    ASSERT_EQ(got.value, want.value);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(got.gradient[k], want.gradient[k]);
    ASSERT_EQ(lattice.dot(f, w), scalar_dot(f, w, 7, 3, 3));
    const double gain = std::uniform_real_distribution<double>(-1e4, 1e4)(rng);
    const double decay = std::uniform_real_distribution<double>(0.0, 10.0)(rng);
    Eigen::VectorXd out(lattice.size());
    lattice.scaled_phi_minus(f, gain, decay, w, out);
    const Eigen::VectorXd want_out = scalar_scaled_phi_minus(f, gain, decay, w, 7, 3, 3);
    for (int i = 0; i < lattice.size(); ++i) ASSERT_EQ(out[i], want_out[i]) << i;
  }
}

TEST(RbfExactness, SharedPositionAxisEqualsItsOwnEvaluation) {
  const RbfLattice eps(kEps), alpha(kAlpha);
  ASSERT_TRUE(alpha.same_axis(0, eps, 0));
  EXPECT_FALSE(alpha.same_axis(1, eps, 1));
  RbfFeatures fe = eps.make_features(), shared = alpha.make_features(), own = alpha.make_features();
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    const RbfLattice::Input qe = random_point(rng, kEps);
    RbfLattice::Input qa = random_point(rng, kAlpha);
    qa[0] = qe[0];
    eps.evaluate(qe, fe);
    alpha.evaluate_values_sharing(qa, shared, 0, fe);
    alpha.evaluate_values(qa, own);
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < own.axis_value[k].size(); ++i) {
        ASSERT_EQ(shared.axis_value[k][i], own.axis_value[k][i]);
      }
    }
  }
}

// Without a trace observer the slave site skips the diagnostics (a fifth
// controller evaluation per step): the run must be the same to the bit.
class CountingObserver final : public TraceObserver {
 public:
  void on_row(const TraceRow& row) override {
    ++rows;
    if (!row.diagnostics.empty()) ++rows_with_diagnostics;
  }
  int rows = 0;
  int rows_with_diagnostics = 0;
};

TEST(RbfExactness, ARunWithoutObserverEqualsTheRunWithOne) {
  Scenario scenario = preset_scenario("paper-calibrated");
  scenario.simulation.duration_s = 12.0;  // past puncture, into the wall
  for (const char* controller : {"backstepping", "tuning"}) {
    CountingObserver observer;
    const SimulationResult with = Simulator(scenario, controller).run(&observer);
    const SimulationResult without = Simulator(scenario, controller).run();
    EXPECT_GT(observer.rows_with_diagnostics, 0);
    EXPECT_EQ(observer.rows_with_diagnostics, observer.rows);
    EXPECT_EQ(with.steps, without.steps);
    const Metrics &a = with.metrics, &b = without.metrics;
    EXPECT_EQ(a.control_tv_n, b.control_tv_n) << controller;
    EXPECT_EQ(a.max_abs_fc_dot_nps, b.max_abs_fc_dot_nps) << controller;
    EXPECT_EQ(a.max_abs_velocity_mps, b.max_abs_velocity_mps) << controller;
    EXPECT_EQ(a.final_measured_force_n, b.final_measured_force_n) << controller;
    EXPECT_EQ(a.force_error_rms_n, b.force_error_rms_n) << controller;
    EXPECT_EQ(a.puncture_time_s, b.puncture_time_s) << controller;
  }
}

}  // namespace
}  // namespace ffteleop
