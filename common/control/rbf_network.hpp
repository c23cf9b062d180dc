// Normalized Gaussian RBF basis on an even 3-D lattice (paper §III-B, REFERENCE §6):
//   φ_i(q) = g_i(q) / Σ_j g_j(q),  g_i(q) = exp(−Σ_k ((q_k − c_ik)/σ_k)²),
// σ_k the lattice spacing of input k. Because the lattice is a tensor product,
// Σ_j g_j factorises per input, so φ is the outer product of three normalized
// 1-D bases: 7 + 3 + 3 = 13 exponentials per evaluation, not 63.
#pragma once

#include <Eigen/Core>
#include <array>

#include "common/scenario/scenario.hpp"

namespace ffteleop {

// φ(q) and, if requested, ∂φ/∂q_k, each a column of `size()` values. Allocated
// once by RbfLattice::make_features(); evaluating never allocates.
struct RbfFeatures {
  Eigen::VectorXd phi;
  std::array<Eigen::VectorXd, 3> dphi_dq;
  // Per-input normalized 1-D bases and their derivatives (scratch).
  std::array<Eigen::VectorXd, 3> axis_value;
  std::array<Eigen::VectorXd, 3> axis_derivative;
};

class RbfLattice {
 public:
  static constexpr int kInputs = 3;
  using Input = std::array<double, kInputs>;

  explicit RbfLattice(const RbfLatticeParams& params);

  int size() const { return size_; }
  RbfFeatures make_features() const;
  // Index of basis (i0, i1, i2): i0 varies slowest.
  int index(int i0, int i1, int i2) const { return (i0 * counts_[1] + i1) * counts_[2] + i2; }
  double centre(int input, int i) const { return min_[input] + i * spacing_[input]; }

  void evaluate(const Input& q, RbfFeatures& out) const;
  void evaluate_with_gradient(const Input& q, RbfFeatures& out) const;

 private:
  void evaluate_axis(int input, double q, RbfFeatures& out, bool with_derivative) const;
  void combine(RbfFeatures& out, bool with_gradient) const;

  std::array<int, kInputs> counts_{};
  std::array<double, kInputs> min_{};
  std::array<double, kInputs> spacing_{};
  int size_ = 0;
};

}  // namespace ffteleop
