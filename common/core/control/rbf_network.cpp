#include "common/core/control/rbf_network.hpp"

#include <algorithm>
#include <cmath>

namespace ffteleop {

namespace {

const double kExpMinus2 = std::exp(-2.0);

// Lattice sizes, at run time or known to the compiler. The kernels below are
// written once over a Dims; the reference lattice (7 × 3 × 3, docs/model.md §7 #7)
// gets fully unrolled code, any other lattice the same code with loop bounds.
struct RuntimeDims {
  int n0, n1, n2;
};
template <int N0, int N1, int N2>
struct FixedDims {
  static constexpr int n0 = N0, n1 = N1, n2 = N2;
};
using ReferenceDims = FixedDims<7, 3, 3>;

template <typename Dims>
RbfContraction contract_kernel(const Dims& d, const RbfFeatures& f, const double* w) {
  const double* a = f.axis_value[0].data();
  const double* b = f.axis_value[1].data();
  const double* c = f.axis_value[2].data();
  const double* da = f.axis_derivative[0].data();
  const double* db = f.axis_derivative[1].data();
  const double* dc = f.axis_derivative[2].data();
  RbfContraction r;
  for (int i0 = 0; i0 < d.n0; ++i0) {
    double bc = 0.0, b_dc = 0.0, db_c = 0.0;  // Σ_i1 Σ_i2 (·) w[i0, i1, i2]
    for (int i1 = 0; i1 < d.n1; ++i1) {
      double cw = 0.0, dcw = 0.0;
      for (int i2 = 0; i2 < d.n2; ++i2) {
        const double wi = w[(i0 * d.n1 + i1) * d.n2 + i2];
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

template <typename Dims>
double dot_kernel(const Dims& d, const RbfFeatures& f, const double* w) {
  const double* a = f.axis_value[0].data();
  const double* b = f.axis_value[1].data();
  const double* c = f.axis_value[2].data();
  double sum = 0.0;
  for (int i0 = 0; i0 < d.n0; ++i0) {
    double bc = 0.0;
    for (int i1 = 0; i1 < d.n1; ++i1) {
      double cw = 0.0;
      for (int i2 = 0; i2 < d.n2; ++i2) cw += c[i2] * w[(i0 * d.n1 + i1) * d.n2 + i2];
      bc += b[i1] * cw;
    }
    sum += a[i0] * bc;
  }
  return sum;
}

template <typename Dims>
void scaled_phi_minus_kernel(const Dims& d, const RbfFeatures& f, double gain, double decay,
                             const double* __restrict w, double* __restrict out) {
  const double* a = f.axis_value[0].data();
  const double* b = f.axis_value[1].data();
  const double* c = f.axis_value[2].data();
  for (int i0 = 0; i0 < d.n0; ++i0) {
    const double ga = gain * a[i0];
    for (int i1 = 0; i1 < d.n1; ++i1) {
      const double gab = ga * b[i1];
      for (int i2 = 0; i2 < d.n2; ++i2) {
        const int i = (i0 * d.n1 + i1) * d.n2 + i2;
        out[i] = gab * c[i2] - decay * w[i];
      }
    }
  }
}

}  // namespace

RbfLattice::RbfLattice(const RbfLatticeParams& params) {
  size_ = 1;
  for (int k = 0; k < kInputs; ++k) {
    const RbfAxisParams& axis = params.axes[k];
    counts_[k] = std::max(axis.count, 1);
    min_[k] = axis.min;
    // A one-centre axis carries no information: its normalized basis is 1.
    spacing_[k] = counts_[k] > 1 ? (axis.max - axis.min) / (counts_[k] - 1) : 1.0;
    inv_spacing_[k] = 1.0 / spacing_[k];
    size_ *= counts_[k];
  }
}

bool RbfLattice::is_reference_lattice() const {
  return counts_[0] == ReferenceDims::n0 && counts_[1] == ReferenceDims::n1 &&
         counts_[2] == ReferenceDims::n2;
}

RbfFeatures RbfLattice::make_features() const {
  RbfFeatures f;
  for (int k = 0; k < kInputs; ++k) {
    f.axis_value[k] = Eigen::VectorXd::Zero(counts_[k]);
    f.axis_derivative[k] = Eigen::VectorXd::Zero(counts_[k]);
  }
  return f;
}

namespace {

// The normalized 1-D basis of one input at u (position in spacings from the
// first centre), and optionally its derivative in q (slope = 2/σ). N > 0 fixes
// the count at compile time (the reference lattice's 7 and 3); N = 0 reads n.
template <int N>
void axis_basis(int runtime_n, double u, double slope, double* value, double* derivative) {
  const int n = N > 0 ? N : runtime_n;
  // Relative to the nearest centre j*, so far outside the lattice the basis
  // saturates at the edge instead of underflowing to 0/0: e_j = g_j / g_j*.
  const double clamped = std::clamp(u, 0.0, double(n - 1));
  const int nearest = static_cast<int>(clamped + 0.5);
  const double d = u - nearest;
  // e_{j+1}/e_j = exp(2(u − j) − 1): one exponential each way, then × e^{−2} per step.
  // The two starting ratios multiply to e^{−2}: one exponential serves both.
  const double up = std::exp(2.0 * d - 1.0);
  value[nearest] = 1.0;
  double sum = 1.0;
  if (nearest + 1 < n) {
    double ratio = up;
    for (int j = nearest + 1; j < n; ++j, ratio *= kExpMinus2) {
      value[j] = value[j - 1] * ratio;
      sum += value[j];
    }
  }
  if (nearest > 0) {
    double ratio = kExpMinus2 / up;  // exp(−2d − 1)
    for (int j = nearest - 1; j >= 0; --j, ratio *= kExpMinus2) {
      value[j] = value[j + 1] * ratio;
      sum += value[j];
    }
  }
  const double inv_sum = 1.0 / sum;
  double mean_index = 0.0;
  for (int j = 0; j < n; ++j) {
    value[j] *= inv_sum;
    mean_index += value[j] * j;
  }
  if (derivative == nullptr) return;
  // d/dq ln g_j = −2(u − j)/σ, so dφ_j/dq = φ_j (d ln g_j − Σ_l φ_l d ln g_l)
  // = (2/σ) φ_j (j − j̄), j̄ = Σ_l φ_l l the basis' centre of mass.
  for (int j = 0; j < n; ++j) derivative[j] = slope * value[j] * (j - mean_index);
}

}  // namespace

void RbfLattice::evaluate_axis(int input, double q, RbfFeatures& out, bool with_derivative) const {
  const int n = counts_[input];
  double* value = out.axis_value[input].data();
  double* derivative = with_derivative ? out.axis_derivative[input].data() : nullptr;
  const double u = (q - min_[input]) * inv_spacing_[input];
  if (std::isnan(u)) {  // propagate, rather than index with a NaN
    out.axis_value[input].setConstant(u);
    out.axis_derivative[input].setConstant(u);
    return;
  }
  const double slope = 2.0 * inv_spacing_[input];
  switch (n) {
    case 7:
      return axis_basis<7>(n, u, slope, value, derivative);
    case 3:
      return axis_basis<3>(n, u, slope, value, derivative);
    default:
      return axis_basis<0>(n, u, slope, value, derivative);
  }
}

void RbfLattice::evaluate(const Input& q, RbfFeatures& out) const {
  for (int k = 0; k < kInputs; ++k) evaluate_axis(k, q[k], out, true);
}

void RbfLattice::evaluate_values(const Input& q, RbfFeatures& out) const {
  for (int k = 0; k < kInputs; ++k) evaluate_axis(k, q[k], out, false);
}

double RbfLattice::dot(const RbfFeatures& f, const ConstVectorRef& w) const {
  if (is_reference_lattice()) return dot_kernel(ReferenceDims{}, f, w.data());
  return dot_kernel(RuntimeDims{counts_[0], counts_[1], counts_[2]}, f, w.data());
}

RbfContraction RbfLattice::contract(const RbfFeatures& f, const ConstVectorRef& w) const {
  if (is_reference_lattice()) return contract_kernel(ReferenceDims{}, f, w.data());
  return contract_kernel(RuntimeDims{counts_[0], counts_[1], counts_[2]}, f, w.data());
}

void RbfLattice::scaled_phi_minus(const RbfFeatures& f, double gain, double decay,
                                  const ConstVectorRef& w, VectorRef out) const {
  if (is_reference_lattice()) {
    scaled_phi_minus_kernel(ReferenceDims{}, f, gain, decay, w.data(), out.data());
  } else {
    scaled_phi_minus_kernel(RuntimeDims{counts_[0], counts_[1], counts_[2]}, f, gain, decay,
                            w.data(), out.data());
  }
}

double RbfLattice::phi_squared_norm(const RbfFeatures& f) const {
  return f.axis_value[0].squaredNorm() * f.axis_value[1].squaredNorm() *
         f.axis_value[2].squaredNorm();
}

void RbfLattice::phi(const RbfFeatures& f, VectorRef out) const {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(size_);
  scaled_phi_minus(f, 1.0, 0.0, zero, out);
}

void RbfLattice::gradient(const RbfFeatures& f, int input, VectorRef out) const {
  int i = 0;
  for (int i0 = 0; i0 < counts_[0]; ++i0) {
    for (int i1 = 0; i1 < counts_[1]; ++i1) {
      for (int i2 = 0; i2 < counts_[2]; ++i2, ++i) {
        const double a = input == 0 ? f.axis_derivative[0][i0] : f.axis_value[0][i0];
        const double b = input == 1 ? f.axis_derivative[1][i1] : f.axis_value[1][i1];
        const double c = input == 2 ? f.axis_derivative[2][i2] : f.axis_value[2][i2];
        out[i] = a * b * c;
      }
    }
  }
}

}  // namespace ffteleop
