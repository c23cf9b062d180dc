#include "common/control/rbf_network.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

RbfLattice::RbfLattice(const RbfLatticeParams& params) {
  size_ = 1;
  for (int k = 0; k < kInputs; ++k) {
    const RbfAxisParams& axis = params.axes[k];
    counts_[k] = std::max(axis.count, 1);
    min_[k] = axis.min;
    // A one-centre axis carries no information: its normalized basis is 1.
    spacing_[k] = counts_[k] > 1 ? (axis.max - axis.min) / (counts_[k] - 1) : 1.0;
    size_ *= counts_[k];
  }
}

RbfFeatures RbfLattice::make_features() const {
  RbfFeatures f;
  f.phi = Eigen::VectorXd::Zero(size_);
  for (int k = 0; k < kInputs; ++k) {
    f.dphi_dq[k] = Eigen::VectorXd::Zero(size_);
    f.axis_value[k] = Eigen::VectorXd::Zero(counts_[k]);
    f.axis_derivative[k] = Eigen::VectorXd::Zero(counts_[k]);
  }
  return f;
}

void RbfLattice::evaluate_axis(int input, double q, RbfFeatures& out,
                               bool with_derivative) const {
  const int n = counts_[input];
  Eigen::VectorXd& value = out.axis_value[input];
  Eigen::VectorXd& derivative = out.axis_derivative[input];
  const double u = (q - min_[input]) / spacing_[input];  // position in spacings
  // Exponents relative to the nearest centre, so far outside the lattice the
  // basis saturates at the edge instead of underflowing to 0/0.
  const double nearest = std::clamp(std::round(u), 0.0, static_cast<double>(n - 1));
  const double nearest_sq = (u - nearest) * (u - nearest);
  double sum = 0.0;
  for (int j = 0; j < n; ++j) {
    const double d = u - j;
    value[j] = std::exp(nearest_sq - d * d);
    sum += value[j];
  }
  value /= sum;
  if (!with_derivative) return;
  // d/dq ln g_j = −2(u − j)/σ; d φ_j/dq = φ_j (d ln g_j − Σ_l φ_l d ln g_l).
  double mean_log_slope = 0.0;
  for (int j = 0; j < n; ++j) {
    derivative[j] = -2.0 * (u - j) / spacing_[input];
    mean_log_slope += value[j] * derivative[j];
  }
  for (int j = 0; j < n; ++j) derivative[j] = value[j] * (derivative[j] - mean_log_slope);
}

void RbfLattice::combine(RbfFeatures& out, bool with_gradient) const {
  const Eigen::VectorXd& a = out.axis_value[0];
  const Eigen::VectorXd& b = out.axis_value[1];
  const Eigen::VectorXd& c = out.axis_value[2];
  const Eigen::VectorXd& da = out.axis_derivative[0];
  const Eigen::VectorXd& db = out.axis_derivative[1];
  const Eigen::VectorXd& dc = out.axis_derivative[2];
  int i = 0;
  for (int i0 = 0; i0 < counts_[0]; ++i0) {
    for (int i1 = 0; i1 < counts_[1]; ++i1) {
      const double ab = a[i0] * b[i1];
      for (int i2 = 0; i2 < counts_[2]; ++i2, ++i) {
        out.phi[i] = ab * c[i2];
        if (with_gradient) {
          out.dphi_dq[0][i] = da[i0] * b[i1] * c[i2];
          out.dphi_dq[1][i] = a[i0] * db[i1] * c[i2];
          out.dphi_dq[2][i] = ab * dc[i2];
        }
      }
    }
  }
}

void RbfLattice::evaluate(const Input& q, RbfFeatures& out) const {
  for (int k = 0; k < kInputs; ++k) evaluate_axis(k, q[k], out, false);
  combine(out, false);
}

void RbfLattice::evaluate_with_gradient(const Input& q, RbfFeatures& out) const {
  for (int k = 0; k < kInputs; ++k) evaluate_axis(k, q[k], out, true);
  combine(out, true);
}

}  // namespace ffteleop
