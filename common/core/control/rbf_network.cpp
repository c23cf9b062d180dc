#include "common/core/control/rbf_network.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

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

// Two doubles in one SSE2 register (x86-64's baseline): the kernels pair
// sums that take the same operations in the same order, so each lane
// computes exactly what the scalar code did (no reassociation).
using Pair = double __attribute__((vector_size(16)));

template <typename Dims>
RbfContraction contract_kernel(const Dims& d, const RbfFeatures& f, const double* w) {
  const double* a = f.axis_value[0].data();
  const double* b = f.axis_value[1].data();
  const double* c = f.axis_value[2].data();
  const double* da = f.axis_derivative[0].data();
  const double* db = f.axis_derivative[1].data();
  const double* dc = f.axis_derivative[2].data();
  Pair value_g0 = {0.0, 0.0};  // φ·w, ∂φ/∂q0·w
  Pair g1_g2 = {0.0, 0.0};     // ∂φ/∂q1·w, ∂φ/∂q2·w
  for (int i0 = 0; i0 < d.n0; ++i0) {
    Pair bc_bdc = {0.0, 0.0};  // Σ_i1 Σ_i2 (b c, b dc) w[i0, i1, i2]
    double db_c = 0.0;         // Σ_i1 Σ_i2 db c w[i0, i1, i2]
    for (int i1 = 0; i1 < d.n1; ++i1) {
      Pair cw_dcw = {0.0, 0.0};
      for (int i2 = 0; i2 < d.n2; ++i2) {
        const double wi = w[(i0 * d.n1 + i1) * d.n2 + i2];
        const Pair c_dc = {c[i2], dc[i2]};
        cw_dcw += c_dc * wi;
      }
      bc_bdc += b[i1] * cw_dcw;
      db_c += db[i1] * cw_dcw[0];
    }
    const Pair a_da = {a[i0], da[i0]};
    value_g0 += a_da * bc_bdc[0];
    const Pair dbc_bdc = {db_c, bc_bdc[1]};
    g1_g2 += a[i0] * dbc_bdc;
  }
  RbfContraction r;
  r.value = value_g0[0];
  r.gradient = {value_g0[1], g1_g2[0], g1_g2[1]};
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

// The reference lattice's update shape, (gain·a_i0·b_i1)·c_i2 − decay·w_i as
// the scalar kernel computes it, with rows (i0, i1) of three weights packed
// in lanes.
using Quad = double __attribute__((vector_size(32)));

// Four rows (twelve weights) in three quads; AVX2 where the machine has it
// (chosen at run time, no FMA), else two SSE2 pairs per quad: the same
// operations per lane either way.
__attribute__((target_clones("avx2", "default"))) void scaled_phi_minus_reference(
    const RbfFeatures& f, double gain, double decay, const double* __restrict w,
    double* __restrict out) {
  constexpr int kRows = ReferenceDims::n0 * ReferenceDims::n1;
  static_assert(ReferenceDims::n2 == 3 && kRows % 4 == 1);
  const double* a = f.axis_value[0].data();
  const double* b = f.axis_value[1].data();
  const double* c = f.axis_value[2].data();
  double gab[kRows];
  for (int i0 = 0; i0 < ReferenceDims::n0; ++i0) {
    const double ga = gain * a[i0];
    for (int i1 = 0; i1 < ReferenceDims::n1; ++i1) gab[i0 * ReferenceDims::n1 + i1] = ga * b[i1];
  }
  const Quad c0 = {c[0], c[1], c[2], c[0]}, c1 = {c[1], c[2], c[0], c[1]},
             c2 = {c[2], c[0], c[1], c[2]};
  const Quad d = {decay, decay, decay, decay};
  int r = 0;
  for (; r + 3 < kRows; r += 4) {
    const double* wr = w + 3 * r;
    double* o = out + 3 * r;
    const double* g = gab + r;
    const Quad g0 = {g[0], g[0], g[0], g[1]}, g1 = {g[1], g[1], g[2], g[2]},
               g2 = {g[2], g[3], g[3], g[3]};
    Quad w0, w1, w2;
    __builtin_memcpy(&w0, wr, sizeof w0);
    __builtin_memcpy(&w1, wr + 4, sizeof w1);
    __builtin_memcpy(&w2, wr + 8, sizeof w2);
    const Quad o0 = g0 * c0 - d * w0, o1 = g1 * c1 - d * w1, o2 = g2 * c2 - d * w2;
    __builtin_memcpy(o, &o0, sizeof o0);
    __builtin_memcpy(o + 4, &o1, sizeof o1);
    __builtin_memcpy(o + 8, &o2, sizeof o2);
  }
  for (int k = 0; k < 3; ++k) out[3 * r + k] = gab[r] * c[k] - decay * w[3 * r + k];
}

// The reference lattice's contraction, two values of i0 side by side:
// lanes (cw, dcw) of i0 and of i0 + 1, each summed over (i1, i2) as
// contract_kernel does; the four totals then take the i0 terms in order.
__attribute__((target_clones("avx2", "default"))) RbfContraction contract_reference(
    const RbfFeatures& f, const double* w) {
  constexpr int n0 = ReferenceDims::n0, n1 = ReferenceDims::n1, n2 = ReferenceDims::n2;
  constexpr int block = n1 * n2;
  const double* a = f.axis_value[0].data();
  const double* b = f.axis_value[1].data();
  const double* c = f.axis_value[2].data();
  const double* da = f.axis_derivative[0].data();
  const double* db = f.axis_derivative[1].data();
  const double* dc = f.axis_derivative[2].data();
  Pair value_g0 = {0.0, 0.0};  // φ·w, ∂φ/∂q0·w
  Pair g1_g2 = {0.0, 0.0};     // ∂φ/∂q1·w, ∂φ/∂q2·w
  int i0 = 0;
  for (; i0 + 1 < n0; i0 += 2) {
    const double* w0 = w + i0 * block;
    const double* w1 = w0 + block;
    Quad bc_bdc = {0.0, 0.0, 0.0, 0.0};  // (b c, b dc) of i0, of i0 + 1
    Quad db_c = {0.0, 0.0, 0.0, 0.0};    // (db c, ·) of i0, of i0 + 1
    for (int i1 = 0; i1 < n1; ++i1) {
      Quad cw_dcw = {0.0, 0.0, 0.0, 0.0};
      for (int i2 = 0; i2 < n2; ++i2) {
        const double u = w0[i1 * n2 + i2], v = w1[i1 * n2 + i2];
        const Quad c_dc = {c[i2], dc[i2], c[i2], dc[i2]};
        const Quad wi = {u, u, v, v};
        cw_dcw += c_dc * wi;
      }
      bc_bdc += b[i1] * cw_dcw;
      db_c += db[i1] * cw_dcw;
    }
    const Quad a_da = {a[i0], da[i0], a[i0 + 1], da[i0 + 1]};
    const Quad bc = {bc_bdc[0], bc_bdc[0], bc_bdc[2], bc_bdc[2]};
    const Quad first = a_da * bc;  // a bc, da bc of i0, of i0 + 1
    const Quad aa = {a[i0], a[i0], a[i0 + 1], a[i0 + 1]};
    const Quad dbc_bdc = {db_c[0], bc_bdc[1], db_c[2], bc_bdc[3]};
    const Quad second = aa * dbc_bdc;  // a db_c, a b_dc of i0, of i0 + 1
    value_g0 += Pair{first[0], first[1]};
    g1_g2 += Pair{second[0], second[1]};
    value_g0 += Pair{first[2], first[3]};
    g1_g2 += Pair{second[2], second[3]};
  }
  for (; i0 < n0; ++i0) {
    Pair bc_bdc = {0.0, 0.0};
    double db_c = 0.0;
    for (int i1 = 0; i1 < n1; ++i1) {
      Pair cw_dcw = {0.0, 0.0};
      for (int i2 = 0; i2 < n2; ++i2) {
        const double wi = w[(i0 * n1 + i1) * n2 + i2];
        const Pair c_dc = {c[i2], dc[i2]};
        cw_dcw += c_dc * wi;
      }
      bc_bdc += b[i1] * cw_dcw;
      db_c += db[i1] * cw_dcw[0];
    }
    const Pair a_da = {a[i0], da[i0]};
    value_g0 += a_da * bc_bdc[0];
    const Pair dbc_bdc = {db_c, bc_bdc[1]};
    g1_g2 += a[i0] * dbc_bdc;
  }
  RbfContraction r;
  r.value = value_g0[0];
  r.gradient = {value_g0[1], g1_g2[0], g1_g2[1]};
  return r;
}

// The reference lattice's φ·w, four values of i0 side by side (the last
// quad's fourth lane unused): each lane sums over (i1, i2) as dot_kernel
// does; the total then takes the i0 terms in order.
__attribute__((target_clones("avx2", "default"))) double dot_reference(const RbfFeatures& f,
                                                                       const double* w) {
  constexpr int n0 = ReferenceDims::n0, n1 = ReferenceDims::n1, n2 = ReferenceDims::n2;
  constexpr int block = n1 * n2;
  static_assert(n0 > 4 && n0 <= 8);
  const double* a = f.axis_value[0].data();
  const double* b = f.axis_value[1].data();
  const double* c = f.axis_value[2].data();
  double sum = 0.0;
  for (int first = 0; first < n0; first += 4) {
    const int lanes = std::min(4, n0 - first);
    auto weight = [&](int lane, int k) {
      return lane < lanes ? w[(first + lane) * block + k] : 0.0;
    };
    Quad bc = {0.0, 0.0, 0.0, 0.0};
    for (int i1 = 0; i1 < n1; ++i1) {
      Quad cw = {0.0, 0.0, 0.0, 0.0};
      for (int i2 = 0; i2 < n2; ++i2) {
        const int k = i1 * n2 + i2;
        const Quad wi = {weight(0, k), weight(1, k), weight(2, k), weight(3, k)};
        cw += c[i2] * wi;
      }
      bc += b[i1] * cw;
    }
    const Quad av = {a[first], a[first + 1], a[first + 2], lanes > 3 ? a[first + 3] : 0.0};
    const Quad terms = av * bc;
    for (int lane = 0; lane < lanes; ++lane) sum += terms[lane];
  }
  return sum;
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

// e_j = g_j / g_j* from the nearest centre outwards; returns Σ e_j (in this
// order). Nearest > 0 fixes the nearest centre at compile time (NEAREST ≥ 0).
template <int N, int Nearest = -1>
inline __attribute__((always_inline)) double unnormalized_basis(int runtime_n, int runtime_nearest,
                                                                double up, double* value) {
  const int n = N > 0 ? N : runtime_n;
  const int nearest = Nearest >= 0 ? Nearest : runtime_nearest;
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
  return sum;
}

// The same with N known: one unrolled body per nearest centre.
template <int N, int... J>
inline __attribute__((always_inline)) double unnormalized_basis_fixed(
    int nearest, double up, double* value, std::integer_sequence<int, J...>) {
  double sum = 0.0;
  static_cast<void>(
      ((nearest == J && (sum = unnormalized_basis<N, J>(N, J, up, value), true)) || ...));
  return sum;
}

// The normalized 1-D basis of one input at u (position in spacings from the
// first centre), and optionally its derivative in q (slope = 2/σ). N > 0 fixes
// the count at compile time (the reference lattice's 7 and 3); N = 0 reads n.
template <int N>
inline __attribute__((always_inline)) void axis_basis(int runtime_n, double u, double slope,
                                                      double* value, double* derivative) {
  const int n = N > 0 ? N : runtime_n;
  // Relative to the nearest centre j*, so far outside the lattice the basis
  // saturates at the edge instead of underflowing to 0/0: e_j = g_j / g_j*.
  const double clamped = std::clamp(u, 0.0, double(n - 1));
  const int nearest = static_cast<int>(clamped + 0.5);
  const double d = u - nearest;
  // e_{j+1}/e_j = exp(2(u − j) − 1): one exponential each way, then × e^{−2} per step.
  // The two starting ratios multiply to e^{−2}: one exponential serves both.
  const double up = std::exp(2.0 * d - 1.0);
  double sum;
  if constexpr (N > 0) {
    sum = unnormalized_basis_fixed<N>(nearest, up, value, std::make_integer_sequence<int, N>{});
  } else {
    sum = unnormalized_basis<0>(n, nearest, up, value);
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

template <int N>
inline __attribute__((always_inline)) void evaluate_axis_n(int n, double min, double inv_spacing,
                                                           double q, Eigen::VectorXd& value,
                                                           Eigen::VectorXd& derivative,
                                                           bool with_derivative) {
  const double u = (q - min) * inv_spacing;
  if (std::isnan(u)) [[unlikely]] {  // propagate, rather than index with a NaN
    value.setConstant(u);
    derivative.setConstant(u);
    return;
  }
  axis_basis<N>(n, u, 2.0 * inv_spacing, value.data(),
                with_derivative ? derivative.data() : nullptr);
}

}  // namespace

void RbfLattice::evaluate_axis(int input, double q, RbfFeatures& out, bool with_derivative) const {
  const int n = counts_[input];
  Eigen::VectorXd& value = out.axis_value[input];
  Eigen::VectorXd& derivative = out.axis_derivative[input];
  switch (n) {
    case 7:
      return evaluate_axis_n<7>(n, min_[input], inv_spacing_[input], q, value, derivative,
                                with_derivative);
    case 3:
      return evaluate_axis_n<3>(n, min_[input], inv_spacing_[input], q, value, derivative,
                                with_derivative);
    default:
      return evaluate_axis_n<0>(n, min_[input], inv_spacing_[input], q, value, derivative,
                                with_derivative);
  }
}

void RbfLattice::evaluate(const Input& q, RbfFeatures& out) const {
  if (is_reference_lattice()) {  // the three axes inlined, with their counts known
    evaluate_axis_n<ReferenceDims::n0>(counts_[0], min_[0], inv_spacing_[0], q[0],
                                       out.axis_value[0], out.axis_derivative[0], true);
    evaluate_axis_n<ReferenceDims::n1>(counts_[1], min_[1], inv_spacing_[1], q[1],
                                       out.axis_value[1], out.axis_derivative[1], true);
    evaluate_axis_n<ReferenceDims::n2>(counts_[2], min_[2], inv_spacing_[2], q[2],
                                       out.axis_value[2], out.axis_derivative[2], true);
    return;
  }
  for (int k = 0; k < kInputs; ++k) evaluate_axis(k, q[k], out, true);
}

void RbfLattice::evaluate_values(const Input& q, RbfFeatures& out) const {
  for (int k = 0; k < kInputs; ++k) evaluate_axis(k, q[k], out, false);
}

bool RbfLattice::same_axis(int input, const RbfLattice& other, int other_input) const {
  return counts_[input] == other.counts_[other_input] && min_[input] == other.min_[other_input] &&
         inv_spacing_[input] == other.inv_spacing_[other_input];
}

void RbfLattice::evaluate_values_sharing(const Input& q, RbfFeatures& out, int shared_input,
                                         const RbfFeatures& from) const {
  if (is_reference_lattice()) {
    for (int k = 0; k < kInputs; ++k) {
      if (k == shared_input) continue;
      if (k == 0) {
        evaluate_axis_n<ReferenceDims::n0>(counts_[0], min_[0], inv_spacing_[0], q[0],
                                           out.axis_value[0], out.axis_derivative[0], false);
      } else if (k == 1) {
        evaluate_axis_n<ReferenceDims::n1>(counts_[1], min_[1], inv_spacing_[1], q[1],
                                           out.axis_value[1], out.axis_derivative[1], false);
      } else {
        evaluate_axis_n<ReferenceDims::n2>(counts_[2], min_[2], inv_spacing_[2], q[2],
                                           out.axis_value[2], out.axis_derivative[2], false);
      }
    }
  } else {
    for (int k = 0; k < kInputs; ++k) {
      if (k != shared_input) evaluate_axis(k, q[k], out, false);
    }
  }
  out.axis_value[shared_input] = from.axis_value[shared_input];
}

double RbfLattice::dot(const RbfFeatures& f, const ConstVectorRef& w) const {
  if (is_reference_lattice()) return dot_reference(f, w.data());
  return dot_kernel(RuntimeDims{counts_[0], counts_[1], counts_[2]}, f, w.data());
}

RbfContraction RbfLattice::contract(const RbfFeatures& f, const ConstVectorRef& w) const {
  if (is_reference_lattice()) return contract_reference(f, w.data());
  return contract_kernel(RuntimeDims{counts_[0], counts_[1], counts_[2]}, f, w.data());
}

void RbfLattice::scaled_phi_minus(const RbfFeatures& f, double gain, double decay,
                                  const ConstVectorRef& w, VectorRef out) const {
  if (is_reference_lattice()) {
    scaled_phi_minus_reference(f, gain, decay, w.data(), out.data());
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
