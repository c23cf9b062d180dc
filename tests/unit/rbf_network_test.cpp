#include "common/control/rbf_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ffteleop {
namespace {

const RbfLatticeParams kEpsLattice = BacksteppingParams{}.rbf_eps;

RbfLattice::Input random_point(std::mt19937_64& rng, const RbfLatticeParams& p, double margin) {
  RbfLattice::Input q;
  for (int k = 0; k < 3; ++k) {
    const double span = p.axes[k].max - p.axes[k].min;
    std::uniform_real_distribution<double> u(p.axes[k].min - margin * span,
                                             p.axes[k].max + margin * span);
    q[k] = u(rng);
  }
  return q;
}

TEST(RbfLattice, HasSixtyThreeBasesForTheReferenceLattice) {
  EXPECT_EQ(RbfLattice(kEpsLattice).size(), 63);
}

TEST(RbfLattice, NormalizedBasisSumsToOneEverywhere) {
  const RbfLattice lattice(kEpsLattice);
  RbfFeatures f = lattice.make_features();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    // Also far outside the lattice, where unnormalized Gaussians underflow.
    lattice.evaluate(random_point(rng, kEpsLattice, trial < 500 ? 0.2 : 50.0), f);
    ASSERT_TRUE(f.phi.allFinite());
    EXPECT_NEAR(f.phi.sum(), 1.0, 1e-12);
    EXPECT_GE(f.phi.minCoeff(), 0.0);
  }
}

TEST(RbfLattice, MatchesTheUnfactorisedDefinition) {
  const RbfLattice lattice(kEpsLattice);
  RbfFeatures f = lattice.make_features();
  const RbfLattice::Input q = {0.0041, 0.0123, -0.0007};
  lattice.evaluate(q, f);
  Eigen::VectorXd g(lattice.size());
  for (int i0 = 0; i0 < 7; ++i0) {
    for (int i1 = 0; i1 < 3; ++i1) {
      for (int i2 = 0; i2 < 3; ++i2) {
        const int idx[3] = {i0, i1, i2};
        double exponent = 0.0;
        for (int k = 0; k < 3; ++k) {
          const double sigma = (kEpsLattice.axes[k].max - kEpsLattice.axes[k].min) /
                               (kEpsLattice.axes[k].count - 1);
          const double d = (q[k] - lattice.centre(k, idx[k])) / sigma;
          exponent -= d * d;
        }
        g[lattice.index(i0, i1, i2)] = std::exp(exponent);
      }
    }
  }
  g /= g.sum();
  EXPECT_LT((f.phi - g).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(RbfLattice, AnalyticGradientMatchesCentralFiniteDifferences) {
  const RbfLattice lattice(kEpsLattice);
  RbfFeatures f = lattice.make_features();
  RbfFeatures plus = lattice.make_features();
  RbfFeatures minus = lattice.make_features();
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const RbfLattice::Input q = random_point(rng, kEpsLattice, 0.1);
    lattice.evaluate_with_gradient(q, f);
    for (int k = 0; k < 3; ++k) {
      const double span = kEpsLattice.axes[k].max - kEpsLattice.axes[k].min;
      const double h = 1e-5 * span;
      RbfLattice::Input qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      lattice.evaluate(qp, plus);
      lattice.evaluate(qm, minus);
      const Eigen::VectorXd fd = (plus.phi - minus.phi) / (2.0 * h);
      // Relative to the gradient's scale (1/spacing), components that are ~0 included.
      const double scale = std::max(f.dphi_dq[k].cwiseAbs().maxCoeff(), 1e-300);
      const double rel = (f.dphi_dq[k] - fd).cwiseAbs().maxCoeff() / scale;
      EXPECT_LT(rel, 1e-5) << "input " << k << " trial " << trial;
    }
  }
}

TEST(RbfLattice, SingleCentreAxisIsConstant) {
  RbfLatticeParams p = kEpsLattice;
  p.axes[2] = {0.0, 0.0, 1};
  const RbfLattice lattice(p);
  EXPECT_EQ(lattice.size(), 21);
  RbfFeatures f = lattice.make_features();
  lattice.evaluate_with_gradient({0.003, 0.01, 123.0}, f);
  EXPECT_NEAR(f.phi.sum(), 1.0, 1e-12);
  EXPECT_EQ(f.dphi_dq[2].cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace ffteleop
