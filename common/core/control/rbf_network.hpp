// Normalized Gaussian RBF basis on an even 3-D lattice (paper §III-B, docs/model.md §6):
//   φ_i(q) = g_i(q) / Σ_j g_j(q),  g_i(q) = exp(−Σ_k ((q_k − c_ik)/σ_k)²),
// σ_k the lattice spacing of input k. Because the lattice is a tensor product,
// Σ_j g_j factorises per input, so φ is the outer product of three normalized
// 1-D bases; and because the centres are evenly spaced one spacing apart, each
// 1-D basis follows from one exponential by recursion (3 per network, not 63).
// Products with weights are tensor contractions, so neither φ nor ∂φ/∂q is
// ever formed on the control path.
#pragma once

#include <Eigen/Core>
#include <array>

#include "common/core/scenario/scenario.hpp"

namespace ffteleop {

// One evaluation at q: the normalized 1-D basis of each input and its derivative.
// Allocated once by RbfLattice::make_features(); evaluating never allocates.
struct RbfFeatures {
  std::array<Eigen::VectorXd, 3> axis_value;
  std::array<Eigen::VectorXd, 3> axis_derivative;
};

// φ(q)·w and ∂φ/∂q_k·w for k = 0..2.
struct RbfContraction {
  double value = 0.0;
  std::array<double, 3> gradient{};
};

class RbfLattice {
 public:
  static constexpr int kInputs = 3;
  using Input = std::array<double, kInputs>;
  using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
  using VectorRef = Eigen::Ref<Eigen::VectorXd>;

  explicit RbfLattice(const RbfLatticeParams& params);

  int size() const { return size_; }
  RbfFeatures make_features() const;
  // Index of basis (i0, i1, i2): i0 varies slowest.
  int index(int i0, int i1, int i2) const { return (i0 * counts_[1] + i1) * counts_[2] + i2; }
  double centre(int input, int i) const { return min_[input] + i * spacing_[input]; }

  void evaluate(const Input& q, RbfFeatures& out) const;
  // φ only: leaves the derivatives stale (for networks whose gradient is unused).
  void evaluate_values(const Input& q, RbfFeatures& out) const;
  // Whether this lattice's axis `input` is `other`'s axis `other_input`
  // (count, first centre, spacing): then their normalized 1-D bases agree.
  bool same_axis(int input, const RbfLattice& other, int other_input) const;
  // evaluate_values(), with the basis of input `shared_input` copied from
  // `from` (evaluated at the same value by a lattice with same_axis()).
  void evaluate_values_sharing(const Input& q, RbfFeatures& out, int shared_input,
                               const RbfFeatures& from) const;

  // φ·w.
  double dot(const RbfFeatures& f, const ConstVectorRef& w) const;
  // φ·w and ∂φ/∂q_k·w together.
  RbfContraction contract(const RbfFeatures& f, const ConstVectorRef& w) const;
  // out = gain·φ − decay·w: the shape of every weight update law (23), (29).
  void scaled_phi_minus(const RbfFeatures& f, double gain, double decay, const ConstVectorRef& w,
                        VectorRef out) const;
  // φ·φ, which factorises per input.
  double phi_squared_norm(const RbfFeatures& f) const;

  // φ and ∂φ/∂q_k as vectors (for tests and diagnostics).
  void phi(const RbfFeatures& f, VectorRef out) const;
  void gradient(const RbfFeatures& f, int input, VectorRef out) const;

 private:
  void evaluate_axis(int input, double q, RbfFeatures& out, bool with_derivative) const;
  bool is_reference_lattice() const;

  std::array<int, kInputs> counts_{};
  std::array<double, kInputs> min_{};
  std::array<double, kInputs> spacing_{};
  std::array<double, kInputs> inv_spacing_{};
  int size_ = 0;
};

}  // namespace ffteleop
