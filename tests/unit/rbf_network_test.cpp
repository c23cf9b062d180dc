#include "common/core/control/rbf_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ffteleop {
namespace {

const RbfLatticeParams kEpsLattice = BacksteppingParams{}.rbf_eps;

Eigen::VectorXd phi_of(const RbfLattice& lattice, const RbfFeatures& f) {
  Eigen::VectorXd phi(lattice.size());
  lattice.phi(f, phi);
  return phi;
}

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
    ASSERT_TRUE(phi_of(lattice, f).allFinite());
    EXPECT_NEAR(phi_of(lattice, f).sum(), 1.0, 1e-12);
    EXPECT_GE(phi_of(lattice, f).minCoeff(), 0.0);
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
          const double sigma =
              (kEpsLattice.axes[k].max - kEpsLattice.axes[k].min) / (kEpsLattice.axes[k].count - 1);
          const double d = (q[k] - lattice.centre(k, idx[k])) / sigma;
          exponent -= d * d;
        }
        g[lattice.index(i0, i1, i2)] = std::exp(exponent);
      }
    }
  }
  g /= g.sum();
  EXPECT_LT((phi_of(lattice, f) - g).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(RbfLattice, AnalyticGradientMatchesCentralFiniteDifferences) {
  const RbfLattice lattice(kEpsLattice);
  RbfFeatures f = lattice.make_features();
  RbfFeatures plus = lattice.make_features();
  RbfFeatures minus = lattice.make_features();
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const RbfLattice::Input q = random_point(rng, kEpsLattice, 0.1);
    lattice.evaluate(q, f);
    Eigen::VectorXd analytic(lattice.size());
    Eigen::VectorXd w = Eigen::VectorXd::Random(lattice.size());
    const RbfContraction contracted = lattice.contract(f, w);
    EXPECT_NEAR(contracted.value, phi_of(lattice, f).dot(w), 1e-14);
    for (int k = 0; k < 3; ++k) {
      lattice.gradient(f, k, analytic);
      // The contraction the control law uses equals the gradient's dot product.
      EXPECT_NEAR(contracted.gradient[k], analytic.dot(w), 1e-12 * analytic.cwiseAbs().sum());
      const double span = kEpsLattice.axes[k].max - kEpsLattice.axes[k].min;
      const double h = 1e-5 * span;
      RbfLattice::Input qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      lattice.evaluate(qp, plus);
      lattice.evaluate(qm, minus);
      const Eigen::VectorXd fd = (phi_of(lattice, plus) - phi_of(lattice, minus)) / (2.0 * h);
      // Relative to the gradient's scale (1/spacing), components that are ~0 included.
      const double scale = std::max(analytic.cwiseAbs().maxCoeff(), 1e-300);
      const double rel = (analytic - fd).cwiseAbs().maxCoeff() / scale;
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
  lattice.evaluate({0.003, 0.01, 123.0}, f);
  EXPECT_NEAR(phi_of(lattice, f).sum(), 1.0, 1e-12);
  Eigen::VectorXd d(lattice.size());
  lattice.gradient(f, 2, d);
  EXPECT_EQ(d.cwiseAbs().maxCoeff(), 0.0);
}

TEST(RbfLattice, PhiSquaredNormFactorises) {
  const RbfLattice lattice(kEpsLattice);
  RbfFeatures f = lattice.make_features();
  lattice.evaluate({0.0061, 0.004, 0.0013}, f);
  EXPECT_NEAR(lattice.phi_squared_norm(f), phi_of(lattice, f).squaredNorm(), 1e-15);
}

TEST(RbfLattice, NanInputGivesNanNotUndefinedBehaviour) {
  const RbfLattice lattice(kEpsLattice);
  RbfFeatures f = lattice.make_features();
  lattice.evaluate({std::nan(""), 0.0, 0.0}, f);
  EXPECT_TRUE(phi_of(lattice, f).hasNaN());
}

}  // namespace
}  // namespace ffteleop

namespace ffteleop {
namespace {

// The unrolled reference-lattice kernels and the general ones must agree with
// the explicit vectors, on the reference lattice and on another one.
TEST(RbfLattice, KernelsMatchExplicitVectorsOnAnyLattice) {
  RbfLatticeParams other = kEpsLattice;
  other.axes[0].count = 5;
  other.axes[1].count = 4;
  other.axes[2].count = 2;
  for (const RbfLatticeParams& params : {kEpsLattice, other}) {
    const RbfLattice lattice(params);
    RbfFeatures f = lattice.make_features();
    lattice.evaluate({0.0052, 0.0071, 0.0004}, f);
    const Eigen::VectorXd w = Eigen::VectorXd::Random(lattice.size());
    const Eigen::VectorXd phi = phi_of(lattice, f);
    EXPECT_NEAR(lattice.dot(f, w), phi.dot(w), 1e-14);
    Eigen::VectorXd out(lattice.size());
    lattice.scaled_phi_minus(f, 2.5, 0.3, w, out);
    EXPECT_LT((out - (2.5 * phi - 0.3 * w)).cwiseAbs().maxCoeff(), 1e-14);
    const RbfContraction r = lattice.contract(f, w);
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd g(lattice.size());
      lattice.gradient(f, k, g);
      EXPECT_NEAR(r.gradient[k], g.dot(w), 1e-12 * (1 + g.cwiseAbs().sum()));
    }
  }
}

}  // namespace
}  // namespace ffteleop
