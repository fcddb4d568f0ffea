#include "synthesis/nonlinear/reduced_forces.h"

#include <immintrin.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

#include "common/error.h"
#include "modal/dual.h"
#include "modal/midedge_director.h"
#include "modal/shell_energy.h"
#include "synthesis/nonlinear/remainder_kernel.h"

namespace shellsound {

namespace {

// ---------------------------------------------------------------------------------------------
// Element kernels. The bending edge values replicate ShellEnergy::triangle_bending (mid-edge
// directors, rotated about the edge by φ + ψ̄; b(e_k, e_k) = 2 e_k·(d_{k+1} − d_{k+2})), on
// positions relative to the element's centroid (the energy is translation invariant; small
// coordinates keep x̄ + u accurate for tiny u). The tests compare them with ShellEnergy.
// ---------------------------------------------------------------------------------------------


// The rest setup's bending pass and the element kernels are in synthesis/nonlinear/remainder_kernel.h
// (bending_forward, bending_backward, element_remainder: one template for the scalar and the
// packed kernel). Their reverse pass is written out by hand: forward-mode duals of 21 variables
// cost about 20 times the energy (10 µs per element here), it costs about 3 times.

// The straightforward forward pass, s_k = b(e_k, e_k) at x̄ + u; used at rest only, to fill
// ShellBendingRest.
void bending_forward_full(const ShellElementRest& r, const double* u, BendingTapeT<double>& tp, double s[3]) {
  using V3 = V3s<double>;
  auto load3 = [](const double* p) { return V3{p[0], p[1], p[2]}; };
  for (int i = 0; i < 3; ++i) tp.x[i] = load3(r.x[i]) + load3(u + 3 * i);
  tp.c = cross(tp.x[1] - tp.x[0], tp.x[2] - tp.x[0]);
  tp.lc = std::sqrt(dot(tp.c, tp.c));
  tp.n = tp.c * (1.0 / tp.lc);
  for (int k = 0; k < 3; ++k) {
    const V3& a = tp.x[(k + 1) % 3];
    const V3& b = tp.x[(k + 2) % 3];
    if (r.has_flap[k]) {
      tp.q[k] = load3(r.x[3 + k]) + load3(u + 9 + 3 * k);
      tp.cf[k] = cross(a - b, tp.q[k] - b);
      tp.lf[k] = std::sqrt(dot(tp.cf[k], tp.cf[k]));
      tp.nf[k] = tp.cf[k] * (1.0 / tp.lf[k]);
      tp.mm[k] = tp.n + tp.nf[k];
      tp.lm[k] = std::sqrt(dot(tp.mm[k], tp.mm[k]));
      tp.m[k] = tp.mm[k] * (1.0 / tp.lm[k]);
    } else {
      tp.m[k] = tp.n;
    }
    const V3 te = b - a;
    tp.lt[k] = std::sqrt(dot(te, te));
    tp.t[k] = te * (1.0 / tp.lt[k]) * r.edge_sign[k];
    const double theta = u[18 + k] + r.rest_offset[k];
    tp.C[k] = std::cos(theta);
    tp.S_[k] = std::sin(theta);
    tp.d[k] = tp.m[k] * tp.C[k] + cross(tp.t[k], tp.m[k]) * tp.S_[k];
  }
  for (int k = 0; k < 3; ++k) {
    const V3 e = tp.x[(k + 2) % 3] - tp.x[(k + 1) % 3];
    s[k] = 2.0 * dot(e, tp.d[(k + 1) % 3] - tp.d[(k + 2) % 3]);
  }
}

}  // namespace

double ShellRemainderKernel::remainder(const ShellElementRest& r, const double* u, double* rho) {
  return element_remainder<false>(r, u, rho);
}

Eigen::VectorXd ShellRemainderKernel::remainder_in_full_space(const Eigen::VectorXd& u) const {
  Eigen::VectorXd rho = Eigen::VectorXd::Zero(u.size());
  double ue[21], re[21];
  for (int e = 0; e < num_elements(); ++e) {
    const std::array<int, 21>& dofs = element_dofs(e);
    for (int i = 0; i < 21; ++i) ue[i] = dofs[size_t(i)] >= 0 ? u[dofs[size_t(i)]] : 0.0;
    remainder(rest(e), ue, re);
    for (int i = 0; i < 21; ++i)
      if (dofs[size_t(i)] >= 0) rho[dofs[size_t(i)]] += re[i];
  }
  return rho;
}

double ShellRemainderKernel::energy(const ShellElementRest& r, const double* u, double* g) {
  double eps_m[3], e[3][3];
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    double D[3];
    for (int c = 0; c < 3; ++c) D[c] = u[3 * b + c] - u[3 * a + c], e[k][c] = r.ebar[k][c] + D[c];
    eps_m[k] = dot3(r.ebar[k], D) + 0.5 * dot3(D, D);
  }
  BendingTapeT<double> tape;
  double eps_b[3];
  bending_forward<false>(r, u, tape, eps_b);
  double Pm[3], Pb[3];
  mat3_vec(r.P, eps_m, Pm);
  mat3_vec(r.P, eps_b, Pb);
  const double W = r.kA_membrane * dot3(eps_m, Pm) + r.kA_bending * dot3(eps_b, Pb);
  if (!g) return W;
  for (int i = 0; i < 21; ++i) g[i] = 0.0;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    for (int c = 0; c < 3; ++c) {
      const double v = 2.0 * r.kA_membrane * Pm[k] * e[k][c];
      g[3 * b + c] += v;
      g[3 * a + c] -= v;
    }
  }
  const double v[3] = {2.0 * r.kA_bending * Pb[0], 2.0 * r.kA_bending * Pb[1], 2.0 * r.kA_bending * Pb[2]};
  bending_backward<false>(r, tape, v, g);
  return W;
}

namespace {

void require_midedge_shell(const ModalModel& model) {
  if (model.kind != "shell")
    throw InputError("modal model of kind '" + model.kind + "': reduced nonlinear forces need a thin-shell model",
                     "use linear synthesis for solids, or compute shell modes with `shellsound modes` (no --solid)");
  if (!model.bending_model.empty() && model.bending_model != "midedge")
    throw InputError("modal model with bending model '" + model.bending_model +
                         "': the reduced nonlinear forces implement the mid-edge (Kirchhoff-Love) energy only",
                     "recompute the modes with `shellsound modes ... --bending midedge` (the default)");
  // The hand-differentiated kernels implement the constant-strain membrane; the curved and the
  // smoothed ones (modes for the thin-sphere cases) have no kernel yet, and mixing a CST
  // remainder with their linear modes would be an inconsistent model.
  if (!model.membrane_model.empty() && model.membrane_model != "cst")
    throw InputError("modal model with membrane model '" + model.membrane_model +
                         "': the reduced nonlinear forces implement the constant-strain (cst) membrane only",
                     "recompute the modes without --membrane (cst, the default), or synthesize linearly "
                     "(in a scene: \"effects\": {\"nonlinear\": \"off\"})");
  const EdgeTopology topo = build_edge_topology(model.mesh);
  if (model.edge_angles.rows() != model.num_modes() || model.edge_angles.cols() != Eigen::Index(topo.edges.size()))
    throw InputError("modal model: /modes/edge_angles is [" + std::to_string(model.edge_angles.rows()) + ", " +
                         std::to_string(model.edge_angles.cols()) + "], expected [" +
                         std::to_string(model.num_modes()) + ", " + std::to_string(topo.edges.size()) +
                         "] (modes x mesh edges): the nonlinear shell energy needs the modes' director angles",
                     "recompute the modes with `shellsound modes` (it writes the edge angles)");
}

}  // namespace

ShellRemainderKernel::ShellRemainderKernel(const ModalModel& model) {
  require_midedge_shell(model);
  const ShellEnergy energy(model.mesh, model.material, BendingModel::midedge,
                           parse_membrane_model(model.membrane_model));
  const TriMesh& mesh = model.mesh;
  const EdgeTopology& topo = energy.topology();
  num_dofs_ = energy.num_dofs();
  const double E = model.material.youngs_modulus, h = model.material.thickness, nu = model.material.poisson_ratio;
  const double k_membrane = E * h / (2 * (1 - nu * nu)), k_bending = E * h * h * h / (24 * (1 - nu * nu));
  const int T = mesh.num_triangles();
  rest_.resize(size_t(T));
  dofs_.resize(size_t(T));
  using V3 = Vec3<double>;
  for (int t = 0; t < T; ++t) {
    ShellElementRest& r = rest_[size_t(t)];
    const std::vector<int> dofs = energy.element_dofs(t);
    if (dofs.size() != 21) throw NumericalError("ShellRemainderKernel: element " + std::to_string(t) + " has " +
                                                std::to_string(dofs.size()) + " dofs, expected 21");
    std::copy(dofs.begin(), dofs.end(), dofs_[size_t(t)].begin());
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) c += mesh.vertices.row(mesh.triangles(t, i)).transpose() / 3.0;
    auto relative = [&](int v, double out[3]) {
      for (int k = 0; k < 3; ++k) out[k] = mesh.vertices(v, k) - c[k];
    };
    for (int i = 0; i < 3; ++i) relative(mesh.triangles(t, i), r.x[i]);
    for (int k = 0; k < 3; ++k) {
      const int ge = topo.triangle_edges[size_t(t)][size_t(k)];
      const EdgeTopology::Edge& edge = topo.edges[size_t(ge)];
      r.edge_sign[k] = mesh.triangles(t, (k + 1) % 3) == edge.v0 ? 1.0 : -1.0;
      r.has_flap[k] = edge.tri[1] >= 0;
      if (r.has_flap[k]) {
        const int other = edge.tri[0] == t ? 1 : 0;
        relative(mesh.triangles(edge.tri[other], edge.local[other]), r.x[3 + k]);
      } else {
        for (int j = 0; j < 3; ++j) r.x[3 + k][j] = 0.0;
      }
    }
    V3 x[3], q[3];
    for (int i = 0; i < 3; ++i) x[i] = V3(r.x[i][0], r.x[i][1], r.x[i][2]);
    for (int k = 0; k < 3; ++k) {
      q[k] = V3(r.x[3 + k][0], r.x[3 + k][1], r.x[3 + k][2]);
      const V3 e = x[(k + 2) % 3] - x[(k + 1) % 3];
      r.ebar[k][0] = e.x, r.ebar[k][1] = e.y, r.ebar[k][2] = e.z;
    }
    // Rest metric ā in the edge basis (e_1, e_2) and the quadratic form P of Q (polarization:
    // Q is a quadratic form in ε, so P_ij = ½ (Q(e_i + e_j) − Q(e_i) − Q(e_j))).
    const V3 e1 = x[0] - x[2], e2 = x[1] - x[0];
    Eigen::Matrix2d abar;
    abar << dot(e1, e1), dot(e1, e2), dot(e1, e2), dot(e2, e2);
    const Eigen::Matrix2d abar_inv = abar.inverse();
    const double area = 0.5 * norm(cross(e1, e2));
    r.kA_membrane = k_membrane * area;
    r.kA_bending = k_bending * area;
    double Qi[3];
    for (int i = 0; i < 3; ++i) {
      double v[3] = {0, 0, 0};
      v[i] = 1;
      Qi[i] = edge_form_energy(v, abar_inv, nu);
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double v[3] = {0, 0, 0};
        v[i] += 1, v[j] += 1;
        r.P[i][j] = i == j ? Qi[i] : 0.5 * (edge_form_energy(v, abar_inv, nu) - Qi[i] - Qi[j]);
      }
    // ψ̄_k exactly as ShellEnergy's constructor: the angle of this face's rest normal from the
    // shared (mean-normal) director about the edge, so the rest triangle is flat in its frame.
    const V3 n = normalized(cross(x[1] - x[0], x[2] - x[0]));
    for (int k = 0; k < 3; ++k) {
      r.rest_offset[k] = 0;
      if (!r.has_flap[k]) continue;
      const V3 dk = midedge_director<double>(x, n, k, &q[k], 0.0, r.edge_sign[k], 0.0);
      const V3 tk = normalized(x[(k + 2) % 3] - x[(k + 1) % 3]) * r.edge_sign[k];
      r.rest_offset[k] = std::atan2(dot(n, cross(tk, dk)), dot(n, dk));
    }
    // Rest edge values by the same code at u = 0, so ε_b(0) = 0 exactly; then J(0).
    // The rest values of the bending pass's intermediates.
    const double zero[21] = {};
    BendingTapeT<double> tape;
    double s0[3];
    bending_forward_full(r, zero, tape, s0);
    ShellBendingRest& b = r.bend;
    auto store = [](const V3s<double>& v, double* out) { out[0] = v.x, out[1] = v.y, out[2] = v.z; };
    store(tape.c, b.c);
    b.lc = tape.lc;
    store(tape.n, b.n);
    for (int k = 0; k < 3; ++k) {
      if (r.has_flap[k]) {
        store(tape.cf[k], b.cf[k]);
        b.lf[k] = tape.lf[k];
        store(tape.nf[k], b.nf[k]);
        store(tape.mm[k], b.mm[k]);
        b.lm[k] = tape.lm[k];
      } else {
        for (int j = 0; j < 3; ++j) b.cf[k][j] = b.nf[k][j] = b.mm[k][j] = 0.0;
        b.lf[k] = b.lm[k] = 1.0;
      }
      store(tape.m[k], b.m[k]);
      b.lt[k] = tape.lt[k];
      store(tape.t[k], b.t[k]);
      b.C[k] = tape.C[k];
      b.S[k] = tape.S_[k];
      store(tape.d[k], b.d[k]);
      store(cross(tape.t[k], tape.m[k]), b.w[k]);
    }
    double eps0[3];
    bending_forward<false>(r, zero, tape, eps0);
    // J(0) row by row: row k = J(0)ᵀ e_k by the reverse pass.
    for (int k = 0; k < 3; ++k) {
      double v[3] = {0, 0, 0}, row[21] = {};
      v[k] = 1.0;
      bending_backward<false>(r, tape, v, row);
      std::copy(row, row + 21, r.J0_bending[k]);
    }
  }
}

ReducedBasis modal_basis(const ModalModel& model, int num_modes) {
  require_midedge_shell(model);
  const int r_all = model.num_modes();
  if (num_modes > r_all)
    throw InputError("--modes " + std::to_string(num_modes) + ": the modal model has only " + std::to_string(r_all) +
                         " modes",
                     "ask for at most " + std::to_string(r_all) + " modes, or recompute the model with more");
  const int r = num_modes <= 0 ? r_all : num_modes;
  const int N = model.mesh.num_vertices();
  const int E = int(model.edge_angles.cols());
  ReducedBasis b;
  b.U.resize(3 * N + E, r);
  b.eigenvalues = model.eigenvalues.head(r);
  b.mode_index.resize(size_t(r));
  for (int j = 0; j < r; ++j) {
    const RowMatrixX3d& s = model.shapes[size_t(j)];
    for (int v = 0; v < N; ++v)
      for (int c = 0; c < 3; ++c) b.U(3 * v + c, j) = s(v, c);
    b.U.col(j).tail(E) = model.edge_angles.row(j).transpose();
    b.mode_index[size_t(j)] = j;
  }
  return b;
}

// ---------------------------------------------------------------------------------------------
// Gather u_e = B q and scatter f += Bᵀ c for a point's rows B (n rows of length r, row-major).
// AVX2/FMA versions when the CPU has them (the build targets baseline x86-64), else scalar.
// ---------------------------------------------------------------------------------------------
namespace {

__attribute__((target("avx2,fma"))) void gather_avx2(const double* B, int n, int r, const double* q, double* out) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double *b0 = B + size_t(j) * r, *b1 = b0 + r, *b2 = b1 + r, *b3 = b2 + r;
    __m256d a0 = _mm256_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
    int k = 0;
    for (; k + 4 <= r; k += 4) {
      const __m256d qv = _mm256_loadu_pd(q + k);
      a0 = _mm256_fmadd_pd(_mm256_loadu_pd(b0 + k), qv, a0);
      a1 = _mm256_fmadd_pd(_mm256_loadu_pd(b1 + k), qv, a1);
      a2 = _mm256_fmadd_pd(_mm256_loadu_pd(b2 + k), qv, a2);
      a3 = _mm256_fmadd_pd(_mm256_loadu_pd(b3 + k), qv, a3);
    }
    // Horizontal sums of the four accumulators.
    const __m256d s01 = _mm256_hadd_pd(a0, a1), s23 = _mm256_hadd_pd(a2, a3);
    const __m256d lo = _mm256_permute2f128_pd(s01, s23, 0x20), hi = _mm256_permute2f128_pd(s01, s23, 0x31);
    double s[4];
    _mm256_storeu_pd(s, _mm256_add_pd(lo, hi));
    for (; k < r; ++k) s[0] += b0[k] * q[k], s[1] += b1[k] * q[k], s[2] += b2[k] * q[k], s[3] += b3[k] * q[k];
    out[j] = s[0], out[j + 1] = s[1], out[j + 2] = s[2], out[j + 3] = s[3];
  }
  for (; j < n; ++j) {
    const double* b = B + size_t(j) * r;
    __m256d a = _mm256_setzero_pd();
    int k = 0;
    for (; k + 4 <= r; k += 4) a = _mm256_fmadd_pd(_mm256_loadu_pd(b + k), _mm256_loadu_pd(q + k), a);
    double s[4];
    _mm256_storeu_pd(s, a);
    double t = (s[0] + s[1]) + (s[2] + s[3]);
    for (; k < r; ++k) t += b[k] * q[k];
    out[j] = t;
  }
}

__attribute__((target("avx2,fma"))) void scatter_avx2(const double* B, int n, int r, const double* c, double* f) {
  int k = 0;
  for (; k + 8 <= r; k += 8) {
    __m256d f0 = _mm256_loadu_pd(f + k), f1 = _mm256_loadu_pd(f + k + 4);
    for (int j = 0; j < n; ++j) {
      const __m256d cj = _mm256_set1_pd(c[j]);
      const double* b = B + size_t(j) * r + k;
      f0 = _mm256_fmadd_pd(cj, _mm256_loadu_pd(b), f0);
      f1 = _mm256_fmadd_pd(cj, _mm256_loadu_pd(b + 4), f1);
    }
    _mm256_storeu_pd(f + k, f0);
    _mm256_storeu_pd(f + k + 4, f1);
  }
  for (; k < r; ++k) {
    double s = f[k];
    for (int j = 0; j < n; ++j) s += c[j] * B[size_t(j) * r + k];
    f[k] = s;
  }
}

// Single-precision storage: rows held as float, converted to double on load; all arithmetic in
// double.
__attribute__((target("avx2,fma"))) void gather_avx2(const float* B, int n, int r, const double* q, double* out) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const float *b0 = B + size_t(j) * r, *b1 = b0 + r, *b2 = b1 + r, *b3 = b2 + r;
    __m256d a0 = _mm256_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
    int k = 0;
    for (; k + 4 <= r; k += 4) {
      const __m256d qv = _mm256_loadu_pd(q + k);
      a0 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b0 + k)), qv, a0);
      a1 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b1 + k)), qv, a1);
      a2 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b2 + k)), qv, a2);
      a3 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b3 + k)), qv, a3);
    }
    const __m256d s01 = _mm256_hadd_pd(a0, a1), s23 = _mm256_hadd_pd(a2, a3);
    const __m256d lo = _mm256_permute2f128_pd(s01, s23, 0x20), hi = _mm256_permute2f128_pd(s01, s23, 0x31);
    double s[4];
    _mm256_storeu_pd(s, _mm256_add_pd(lo, hi));
    for (; k < r; ++k)
      s[0] += double(b0[k]) * q[k], s[1] += double(b1[k]) * q[k], s[2] += double(b2[k]) * q[k],
          s[3] += double(b3[k]) * q[k];
    out[j] = s[0], out[j + 1] = s[1], out[j + 2] = s[2], out[j + 3] = s[3];
  }
  for (; j < n; ++j) {
    const float* b = B + size_t(j) * r;
    __m256d a = _mm256_setzero_pd();
    int k = 0;
    for (; k + 4 <= r; k += 4) a = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b + k)), _mm256_loadu_pd(q + k), a);
    double s[4];
    _mm256_storeu_pd(s, a);
    double t = (s[0] + s[1]) + (s[2] + s[3]);
    for (; k < r; ++k) t += double(b[k]) * q[k];
    out[j] = t;
  }
}

__attribute__((target("avx2,fma"))) void scatter_avx2(const float* B, int n, int r, const double* c, double* f) {
  int k = 0;
  for (; k + 8 <= r; k += 8) {
    __m256d f0 = _mm256_loadu_pd(f + k), f1 = _mm256_loadu_pd(f + k + 4);
    for (int j = 0; j < n; ++j) {
      const __m256d cj = _mm256_set1_pd(c[j]);
      const float* b = B + size_t(j) * r + k;
      f0 = _mm256_fmadd_pd(cj, _mm256_cvtps_pd(_mm_loadu_ps(b)), f0);
      f1 = _mm256_fmadd_pd(cj, _mm256_cvtps_pd(_mm_loadu_ps(b + 4)), f1);
    }
    _mm256_storeu_pd(f + k, f0);
    _mm256_storeu_pd(f + k + 4, f1);
  }
  for (; k < r; ++k) {
    double s = f[k];
    for (int j = 0; j < n; ++j) s += c[j] * double(B[size_t(j) * r + k]);
    f[k] = s;
  }
}

// AVX-512 versions (8 doubles per vector, masked tails), for CPUs that have it. GCC 12's
// intrinsics headers fill unused lanes from _mm256_undefined_pd(), which -Wmaybe-uninitialized
// reports as a false positive; silenced for these functions only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// (float rows on AVX-512 go through gather_avx512_f32 below.)
__attribute__((target("avx512f,avx512vl"))) inline __m512d load8(const double* p, __mmask8 m) {
  return _mm512_maskz_loadu_pd(m, p);
}

__attribute__((target("avx512f,avx512vl"))) void gather_avx512(const double* B, int n, int r, const double* q, double* out) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double *b0 = B + size_t(j) * r, *b1 = b0 + r, *b2 = b1 + r, *b3 = b2 + r;
    __m512d a0 = _mm512_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
    for (int k = 0; k < r; k += 8) {
      const __mmask8 m = r - k >= 8 ? __mmask8(0xff) : __mmask8((1u << (r - k)) - 1);
      const __m512d qv = _mm512_maskz_loadu_pd(m, q + k);
      a0 = _mm512_fmadd_pd(load8(b0 + k, m), qv, a0);
      a1 = _mm512_fmadd_pd(load8(b1 + k, m), qv, a1);
      a2 = _mm512_fmadd_pd(load8(b2 + k, m), qv, a2);
      a3 = _mm512_fmadd_pd(load8(b3 + k, m), qv, a3);
    }
    out[j] = _mm512_reduce_add_pd(a0), out[j + 1] = _mm512_reduce_add_pd(a1);
    out[j + 2] = _mm512_reduce_add_pd(a2), out[j + 3] = _mm512_reduce_add_pd(a3);
  }
  for (; j < n; ++j) {
    const double* b = B + size_t(j) * r;
    __m512d a = _mm512_setzero_pd();
    for (int k = 0; k < r; k += 8) {
      const __mmask8 m = r - k >= 8 ? __mmask8(0xff) : __mmask8((1u << (r - k)) - 1);
      a = _mm512_fmadd_pd(load8(b + k, m), _mm512_maskz_loadu_pd(m, q + k), a);
    }
    out[j] = _mm512_reduce_add_pd(a);
  }
}

// f += Bᵀ c: 32 columns at a time in four independent accumulators, so that the 21-row sums
// are not one chain of dependent FMAs (latency, not throughput, bounded the 16-column version).
__attribute__((target("avx512f,avx512vl"))) void scatter_avx512(const double* B, int n, int r, const double* c, double* f) {
  int k = 0;
  for (; k + 32 <= r; k += 32) {
    __m512d a0 = _mm512_loadu_pd(f + k), a1 = _mm512_loadu_pd(f + k + 8), a2 = _mm512_loadu_pd(f + k + 16),
            a3 = _mm512_loadu_pd(f + k + 24);
    for (int j = 0; j < n; ++j) {
      const __m512d cj = _mm512_set1_pd(c[j]);
      const double* b = B + size_t(j) * r + k;
      a0 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b), a0);
      a1 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b + 8), a1);
      a2 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b + 16), a2);
      a3 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b + 24), a3);
    }
    _mm512_storeu_pd(f + k, a0), _mm512_storeu_pd(f + k + 8, a1);
    _mm512_storeu_pd(f + k + 16, a2), _mm512_storeu_pd(f + k + 24, a3);
  }
  for (; k < r; k += 8) {
    const __mmask8 m = r - k >= 8 ? __mmask8(0xff) : __mmask8((1u << (r - k)) - 1);
    __m512d a = _mm512_maskz_loadu_pd(m, f + k);
    for (int j = 0; j < n; ++j) a = _mm512_fmadd_pd(_mm512_set1_pd(c[j]), _mm512_maskz_loadu_pd(m, B + size_t(j) * r + k), a);
    _mm512_mask_storeu_pd(f + k, m, a);
  }
}

// float32 rows on AVX-512: the arithmetic in float too (16 lanes, no conversions in the inner
// loops). Gather: u_j = Σ_k B_jk q̃_k with q̃ = float(q), four rows at a time, each row's 16 lane
// sums added in double. Scatter: the point's Bᵀ c (21 terms per column) summed in float, then
// added to f in double, so the long sum over points stays in double.
__attribute__((target("avx512f,avx512vl,avx512dq"))) inline double sum16(__m512 a) {
  return _mm512_reduce_add_pd(
      _mm512_add_pd(_mm512_cvtps_pd(_mm512_castps512_ps256(a)), _mm512_cvtps_pd(_mm512_extractf32x8_ps(a, 1))));
}
// f[0..15] += a (masked by m), in double.
__attribute__((target("avx512f,avx512vl,avx512dq"))) inline void add16(double* f, __m512 a, __mmask16 m) {
  const __mmask8 m0 = __mmask8(m), m1 = __mmask8(m >> 8);
  _mm512_mask_storeu_pd(f, m0, _mm512_add_pd(_mm512_maskz_loadu_pd(m0, f), _mm512_cvtps_pd(_mm512_castps512_ps256(a))));
  if (m1)
    _mm512_mask_storeu_pd(f + 8, m1,
                          _mm512_add_pd(_mm512_maskz_loadu_pd(m1, f + 8), _mm512_cvtps_pd(_mm512_extractf32x8_ps(a, 1))));
}

__attribute__((target("avx512f,avx512vl,avx512dq"))) void gather_avx512_f32(const float* B, int n, int r, size_t ld,
                                                                          const float* qf, double* out) {
  int j = 0;
  // Nine rows at a time (an interior element's 18 rows in two passes): nine independent
  // accumulators, one load of q per nine rows.
  for (; j + 9 <= n; j += 9) {
    const float* b = B + size_t(j) * ld;
    __m512 a[9];
    for (int i = 0; i < 9; ++i) a[i] = _mm512_setzero_ps();
    for (int k = 0; k < r; k += 16) {
      const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
      const __m512 qv = _mm512_maskz_loadu_ps(m, qf + k);
      for (int i = 0; i < 9; ++i) a[i] = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b + size_t(i) * ld + k), qv, a[i]);
    }
    for (int i = 0; i < 9; ++i) out[j + i] = sum16(a[i]);
  }
  for (; j + 4 <= n; j += 4) {
    const float *b0 = B + size_t(j) * ld, *b1 = b0 + ld, *b2 = b1 + ld, *b3 = b2 + ld;
    __m512 a0 = _mm512_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
    for (int k = 0; k < r; k += 16) {
      const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
      const __m512 qv = _mm512_maskz_loadu_ps(m, qf + k);
      a0 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b0 + k), qv, a0);
      a1 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b1 + k), qv, a1);
      a2 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b2 + k), qv, a2);
      a3 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b3 + k), qv, a3);
    }
    out[j] = sum16(a0), out[j + 1] = sum16(a1), out[j + 2] = sum16(a2), out[j + 3] = sum16(a3);
  }
  for (; j < n; ++j) {
    const float* b = B + size_t(j) * ld;
    __m512 a = _mm512_setzero_ps();
    for (int k = 0; k < r; k += 16) {
      const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
      a = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b + k), _mm512_maskz_loadu_ps(m, qf + k), a);
    }
    out[j] = sum16(a);
  }
}

__attribute__((target("avx512f,avx512vl,avx512dq"))) void scatter_avx512_f32(const float* B, int n, int r, size_t ld,
                                                                           const double* c, double* f) {
  __m512 cf[21];
  for (int j = 0; j < n; ++j) cf[j] = _mm512_set1_ps(float(c[j]));
  int k = 0;
  for (; k + 64 <= r; k += 64) {
    __m512 a0 = _mm512_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
    for (int j = 0; j < n; ++j) {
      const float* b = B + size_t(j) * ld + k;
      a0 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b), a0);
      a1 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b + 16), a1);
      a2 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b + 32), a2);
      a3 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b + 48), a3);
    }
    add16(f + k, a0, 0xffff), add16(f + k + 16, a1, 0xffff), add16(f + k + 32, a2, 0xffff), add16(f + k + 48, a3, 0xffff);
  }
  for (; k < r; k += 16) {  // the last columns: three accumulators over the rows, for the same reason
    const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
    __m512 a0 = _mm512_setzero_ps(), a1 = a0, a2 = a0;
    int j = 0;
    for (; j + 3 <= n; j += 3) {
      a0 = _mm512_fmadd_ps(cf[j], _mm512_maskz_loadu_ps(m, B + size_t(j) * ld + k), a0);
      a1 = _mm512_fmadd_ps(cf[j + 1], _mm512_maskz_loadu_ps(m, B + size_t(j + 1) * ld + k), a1);
      a2 = _mm512_fmadd_ps(cf[j + 2], _mm512_maskz_loadu_ps(m, B + size_t(j + 2) * ld + k), a2);
    }
    for (; j < n; ++j) a0 = _mm512_fmadd_ps(cf[j], _mm512_maskz_loadu_ps(m, B + size_t(j) * ld + k), a0);
    add16(f + k, _mm512_add_ps(_mm512_add_ps(a0, a1), a2), m);
  }
}

#pragma GCC diagnostic pop

template <class T>
void gather_scalar(const T* B, int n, int r, const double* q, double* out) {
  for (int j = 0; j < n; ++j) {
    double s = 0;
    for (int k = 0; k < r; ++k) s += double(B[size_t(j) * r + k]) * q[k];
    out[j] = s;
  }
}
template <class T>
void scatter_scalar(const T* B, int n, int r, const double* c, double* f) {
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < r; ++k) f[k] += c[j] * double(B[size_t(j) * r + k]);
}

// Static initializers may run before libgcc has probed the CPU: probe explicitly.
bool cpu_has(const char* what) {
  __builtin_cpu_init();
  if (std::string(what) == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
}
const bool kHaveAvx2 = cpu_has("avx2");
const bool kHaveAvx512 = cpu_has("avx512");

template <class T>
void gather_rows(const T* B, int n, int r, const double* q, double* out) {
  if constexpr (std::is_same_v<T, double>)
    if (kHaveAvx512) return gather_avx512(B, n, r, q, out);
  if (kHaveAvx2) gather_avx2(B, n, r, q, out);
  else gather_scalar(B, n, r, q, out);
}
// The row stride of a cubature point's rows: float rows on AVX-512 start on 64-byte lines (r
// rounded up to 16 values), so that no 16-lane load straddles two lines; otherwise r.
template <class T>
size_t cubature_row_stride(int r) {
  if (std::is_same_v<T, float> && kHaveAvx512) return (size_t(r) + 15) / 16 * 16;
  return size_t(r);
}
// A cubature point's gather: float rows on AVX-512 use float arithmetic, with qf = float(q).
// ld is cubature_row_stride<T>(r).
template <class T>
void gather_point(const T* B, int n, int r, size_t ld, const double* q, const float* qf, double* out) {
  if constexpr (std::is_same_v<T, float>)
    if (kHaveAvx512) return gather_avx512_f32(B, n, r, ld, qf, out);
  gather_rows(B, n, r, q, out);
}
// f += Bᵀ c; ld as for gather_point (the rows of the exact remainder's U have stride r).
template <class T>
void scatter_rows(const T* B, int n, int r, size_t ld, const double* c, double* f) {
  if (kHaveAvx512) {
    if constexpr (std::is_same_v<T, float>) scatter_avx512_f32(B, n, r, ld, c, f);
    else scatter_avx512(B, n, r, c, f);
  }
  else if (kHaveAvx2) scatter_avx2(B, n, r, c, f);
  else scatter_scalar(B, n, r, c, f);
}



// ---------------------------------------------------------------------------------------------
// Packed evaluation: elements with three flaps (all but the boundary's) go through the AVX-512
// kernel eight at a time; the batch's rest data is the eight elements' fields side by side.
// ---------------------------------------------------------------------------------------------
bool has_all_flaps(const ShellElementRest& r) { return r.has_flap[0] && r.has_flap[1] && r.has_flap[2]; }

}  // namespace

// ElementRestT<F> is F fields, then has_flap, then ShellBendingRestT<F> (F fields only): both
// runs of F are copied lane by lane.
ElementRestT<Lane8> pack_rests(const ShellElementRest* const rests[8]) {
  constexpr size_t head = offsetof(ShellElementRest, has_flap) / sizeof(double);
  constexpr size_t tail = sizeof(ShellBendingRest) / sizeof(double);
  static_assert(offsetof(ElementRestT<Lane8>, has_flap) == head * sizeof(Lane8), "rest layout");
  static_assert(sizeof(ShellBendingRestT<Lane8>) == tail * sizeof(Lane8), "bending rest layout");
  ElementRestT<Lane8> out;
  for (int l = 0; l < 8; ++l) {
    const double* src = &rests[l]->x[0][0];
    Lane8* dst = &out.x[0][0];
    for (size_t i = 0; i < head; ++i) dst[i].v[l] = src[i];
    src = &rests[l]->bend.c[0];
    dst = &out.bend.c[0];
    for (size_t i = 0; i < tail; ++i) dst[i].v[l] = src[i];
  }
  for (int k = 0; k < 3; ++k) out.has_flap[k] = 1;
  return out;
}

namespace {

// The order in which to evaluate `elements` (batched ones first) and the batches' rest data:
// positions 0 .. 8·packed.size() − 1 of `order` are the packed batches, in order.
struct ElementBatches {
  std::vector<int> order;
  std::vector<ElementRestT<Lane8>> packed;
};
ElementBatches make_batches(const ShellRemainderKernel& kernel, const std::vector<int>& elements) {
  ElementBatches b;
  std::vector<int> full, rest;
  for (size_t i = 0; i < elements.size(); ++i)
    (has_all_flaps(kernel.rest(elements[i])) ? full : rest).push_back(int(i));
  const size_t batched = full.size() / 8 * 8;
  b.order.assign(full.begin(), full.begin() + std::ptrdiff_t(batched));
  b.order.insert(b.order.end(), full.begin() + std::ptrdiff_t(batched), full.end());
  b.order.insert(b.order.end(), rest.begin(), rest.end());
  for (size_t i = 0; i < batched; i += 8) {
    const ShellElementRest* eight[8];
    for (int l = 0; l < 8; ++l) eight[l] = &kernel.rest(elements[size_t(b.order[i + size_t(l)])]);
    b.packed.push_back(pack_rests(eight));
  }
  return b;
}

// ---------------------------------------------------------------------------------------------
// The exact remainder: all elements, weight 1, through the full displacement u = U q.
// ---------------------------------------------------------------------------------------------
class ExactRemainder final : public ReducedRemainder {
 public:
  ExactRemainder(const ModalModel& model, const ReducedBasis& basis) : kernel_(model), U_(basis.U) {
    if (U_.rows() != kernel_.num_dofs())
      throw InputError("reduced basis has " + std::to_string(U_.rows()) + " rows, the shell model has " +
                           std::to_string(kernel_.num_dofs()) + " dofs",
                       "build the basis with modal_basis() from the same modal model");
    std::vector<int> all(size_t(kernel_.num_elements()));
    for (int e = 0; e < kernel_.num_elements(); ++e) all[size_t(e)] = e;
    batches_ = make_batches(kernel_, all);
  }
  int dimension() const override { return int(U_.cols()); }
  // u = U q and force = Uᵀ g with the same row kernels as the cubature (U row-major).
  double evaluate(const Eigen::VectorXd& q, Eigen::VectorXd* force) const override {
    const int r = int(U_.cols()), n = int(U_.rows());
    Eigen::VectorXd u(n);
    gather_rows(U_.data(), n, r, q.data(), u.data());
    Eigen::VectorXd g;
    if (force) g = Eigen::VectorXd::Zero(n);
    double V = 0, ue[21], rho[21];
    size_t i = 0;
    if (kHaveAvx512) {
      alignas(64) Lane8 u8[21], rho8[21], V8;
      for (size_t b = 0; b < batches_.packed.size(); ++b) {
        for (int l = 0; l < 8; ++l) {
          const std::array<int, 21>& dofs = kernel_.element_dofs(batches_.order[8 * b + size_t(l)]);
          for (int j = 0; j < 21; ++j) u8[j].v[l] = u[dofs[size_t(j)]];  // all 21 slots used
        }
        V += packed_element_remainder(batches_.packed[b], u8, force ? rho8 : nullptr, &V8);
        if (!force) continue;
        for (int l = 0; l < 8; ++l) {
          const std::array<int, 21>& dofs = kernel_.element_dofs(batches_.order[8 * b + size_t(l)]);
          for (int j = 0; j < 21; ++j) g[dofs[size_t(j)]] += rho8[j].v[l];
        }
      }
      i = 8 * batches_.packed.size();
    }
    for (; i < batches_.order.size(); ++i) {
      const int e = batches_.order[i];
      const std::array<int, 21>& dofs = kernel_.element_dofs(e);
      for (int j = 0; j < 21; ++j) ue[j] = dofs[size_t(j)] >= 0 ? u[dofs[size_t(j)]] : 0.0;
      V += ShellRemainderKernel::remainder(kernel_.rest(e), ue, force ? rho : nullptr);
      if (force)
        for (int j = 0; j < 21; ++j)
          if (dofs[size_t(j)] >= 0) g[dofs[size_t(j)]] += rho[j];
    }
    if (force) {
      force->setZero(r);
      scatter_rows(U_.data(), n, r, size_t(r), g.data(), force->data());
    }
    return V;
  }

 private:
  ShellRemainderKernel kernel_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> U_;
  ElementBatches batches_;  // all elements (order[i] is an element index)
};

// ---------------------------------------------------------------------------------------------
// The cubature remainder. Layout: arena_ holds, point after point, that point's used rows of U
// (n_p ≤ 18 rows × r values, row-major, 64-byte aligned starts); rest_ the points' rest data in
// the same order; slots_ which local slot each row feeds. One evaluation streams arena_ once.
//
// The rows are stored relative to the element's first vertex: for vertex slot s, U_s − U_{s mod 3}
// (slots 0–2 are that vertex's x, y, z), so the element sees u' = u − t with t its first vertex's
// displacement. Nothing changes in exact arithmetic: the element energy is invariant under
// translation, K_e annihilates translations, so ρ(u') = ρ(u), and Σ_{s ≡ c} ρ_s = 0 for each
// component c, so Σ_s U_sᵀ ρ_s = Σ_{s ≥ 3} (U_s − U_{s mod 3})ᵀ ρ_s. Slots 0–2 are then zero and
// not stored: 18 rows instead of 21, 14 % less to stream per evaluation. The differences of
// neighbouring rows are also smaller than the rows, so float32 rounds them less in absolute terms.
// ---------------------------------------------------------------------------------------------
constexpr int kFirstStoredSlot = 3;  // slots 0..2 (first vertex) are zero in the relative rows
template <class T>
class CubatureRemainder final : public ReducedRemainder {
 public:
  CubatureRemainder(const ModalModel& model, const ReducedBasis& basis, const CubatureRule& rule) : r_(basis.dimension()) {
    if (rule.elements.size() != rule.weights.size())
      throw InputError("cubature rule: " + std::to_string(rule.elements.size()) + " elements but " +
                           std::to_string(rule.weights.size()) + " weights",
                       "retrain it with `shellsound cubature`");
    if (rule.num_modes != 0 && rule.num_modes != r_)
      throw InputError("cubature rule trained for r = " + std::to_string(rule.num_modes) +
                           " modes, the reduced basis has " + std::to_string(r_),
                       "use the same number of modes as the cubature file (or retrain with `shellsound cubature "
                       "--modes " + std::to_string(r_) + "`)");
    if (!rule.mode_index.empty() && rule.mode_index != basis.mode_index)
      throw InputError("cubature rule trained for another basis (its mode list differs from the basis's)",
                       "retrain it with `shellsound cubature` for this basis");
    const ShellRemainderKernel kernel(model);
    if (basis.U.rows() != kernel.num_dofs())
      throw InputError("reduced basis has " + std::to_string(basis.U.rows()) + " rows, the shell model has " +
                           std::to_string(kernel.num_dofs()) + " dofs",
                       "build the basis with modal_basis() from the same modal model");
    const size_t stride_align = 64 / sizeof(T);  // values per 64 bytes
    size_t total = 0;
    for (size_t p = 0; p < rule.elements.size(); ++p) {
      const int e = rule.elements[p];
      if (e < 0 || e >= kernel.num_elements())
        throw InputError("cubature rule: element " + std::to_string(e) + " is out of range (the model has " +
                             std::to_string(kernel.num_elements()) + " elements)",
                         "retrain it with `shellsound cubature` for this model");
    }
    // Points in batch order (synthesis/nonlinear/remainder_kernel.h): batches_.order[i] is a rule index.
    batches_ = make_batches(kernel, rule.elements);
    std::vector<int> elements(rule.elements.size());  // points_[i]'s element
    for (size_t i = 0; i < batches_.order.size(); ++i) {
      const size_t p = size_t(batches_.order[i]);
      const int e = rule.elements[p];
      elements[i] = e;
      if (!(rule.weights[p] >= 0) || !std::isfinite(rule.weights[p]))
        throw InputError("cubature rule: weight " + std::to_string(p) + " is negative or not finite",
                         "retrain it with `shellsound cubature`");
      Point pt;
      pt.weight = rule.weights[p];
      pt.offset = total;
      const std::array<int, 21>& dofs = kernel.element_dofs(e);
      for (int slot = kFirstStoredSlot; slot < 21; ++slot)
        if (dofs[size_t(slot)] >= 0) pt.slots[pt.rows++] = slot;
      total += (size_t(pt.rows) * ld_ + stride_align - 1) / stride_align * stride_align;
      points_.push_back(pt);
      rest_.push_back(kernel.rest(e));
    }
    arena_storage_.assign(total + stride_align, 0.0);
    // 64-byte aligned base.
    const size_t mis = (reinterpret_cast<uintptr_t>(arena_storage_.data()) / sizeof(T)) % stride_align;
    arena_ = arena_storage_.data() + (mis ? stride_align - mis : 0);
    for (size_t p = 0; p < points_.size(); ++p) {
      const std::array<int, 21>& dofs = kernel.element_dofs(elements[p]);
      T* B = arena_ + points_[p].offset;
      for (int j = 0; j < points_[p].rows; ++j) {
        const int slot = points_[p].slots[j], dof = dofs[size_t(slot)];
        // Vertex slots relative to the element's first vertex (slots 0–2: its x, y, z); the
        // director angles (slots 18–20) as they are.
        const int origin = slot < 18 ? dofs[size_t(slot % 3)] : -1;
        for (int k = 0; k < r_; ++k)
          B[size_t(j) * ld_ + size_t(k)] = T(basis.U(dof, k) - (origin >= 0 ? basis.U(origin, k) : 0.0));
      }
    }
  }
  int dimension() const override { return r_; }
  double evaluate(const Eigen::VectorXd& q, Eigen::VectorXd* force) const override {
    if (force) force->setZero(r_);
    double V = 0, rows[21], u[21], rho[21], c[21];
    std::vector<float> qf;
    if constexpr (std::is_same_v<T, float>) qf.assign(q.data(), q.data() + r_);
    size_t p = 0;
    if (kHaveAvx512) {
      alignas(64) Lane8 u8[21], rho8[21], V8;
      for (size_t b = 0; b < batches_.packed.size(); ++b) {
        for (int l = 0; l < 8; ++l) {
          const Point& pt = points_[8 * b + size_t(l)];
          gather_point(arena_ + pt.offset, pt.rows, r_, ld_, q.data(), qf.data(), rows);  // 18 rows, slots 3..20
          for (int j = 0; j < kFirstStoredSlot; ++j) u8[j].v[l] = 0.0;
          for (int j = kFirstStoredSlot; j < 21; ++j) u8[j].v[l] = rows[j - kFirstStoredSlot];
        }
        packed_element_remainder(batches_.packed[b], u8, force ? rho8 : nullptr, &V8);
        for (int l = 0; l < 8; ++l) V += points_[8 * b + size_t(l)].weight * V8.v[l];
        if (!force) continue;
        for (int l = 0; l < 8; ++l) {
          const Point& pt = points_[8 * b + size_t(l)];
          for (int j = kFirstStoredSlot; j < 21; ++j) c[j - kFirstStoredSlot] = pt.weight * rho8[j].v[l];
          scatter_rows(arena_ + pt.offset, pt.rows, r_, ld_, c, force->data());
        }
      }
      p = 8 * batches_.packed.size();
    }
    for (; p < points_.size(); ++p) {
      const Point& pt = points_[p];
      const T* B = arena_ + pt.offset;
      gather_point(B, pt.rows, r_, ld_, q.data(), qf.data(), rows);
      // Ask for the next point's rows now, so that memory works while the kernel computes.
      if (p + 1 < points_.size()) prefetch_points(p + 1, 1);
      for (int i = 0; i < 21; ++i) u[i] = 0.0;
      for (int j = 0; j < pt.rows; ++j) u[pt.slots[j]] = rows[j];
      V += pt.weight * ShellRemainderKernel::remainder(rest_[p], u, force ? rho : nullptr);
      if (!force) continue;
      for (int j = 0; j < pt.rows; ++j) c[j] = pt.weight * rho[pt.slots[j]];
      scatter_rows(B, pt.rows, r_, ld_, c, force->data());
    }
    return V;
  }

 private:
  struct Point {
    size_t offset = 0;
    int rows = 0;
    int slots[21];
    double weight = 0;
  };
  // Points first .. first + count − 1 into L2 while the kernel computes.
  void prefetch_points(size_t first, size_t count) const {
    for (size_t p = first; p < std::min(first + count, points_.size()); ++p) {
      const char* next = reinterpret_cast<const char*>(arena_ + points_[p].offset);
      const size_t bytes = size_t(points_[p].rows) * ld_ * sizeof(T);
      for (size_t b = 0; b < bytes; b += 64) _mm_prefetch(next + b, _MM_HINT_T1);
    }
  }

  int r_;
  size_t ld_ = cubature_row_stride<T>(r_);  // row stride in the arena
  std::vector<Point> points_;  // in batch order
  ElementBatches batches_;
  std::vector<ShellElementRest> rest_;
  std::vector<T> arena_storage_;
  T* arena_ = nullptr;
};

}  // namespace

std::unique_ptr<ReducedRemainder> make_exact_remainder(const ModalModel& model, const ReducedBasis& basis) {
  return std::make_unique<ExactRemainder>(model, basis);
}

std::unique_ptr<ReducedRemainder> make_cubature_remainder(const ModalModel& model, const ReducedBasis& basis,
                                                          const CubatureRule& rule, CubatureStorage storage) {
  if (storage == CubatureStorage::float32) return std::make_unique<CubatureRemainder<float>>(model, basis, rule);
  return std::make_unique<CubatureRemainder<double>>(model, basis, rule);
}

}  // namespace shellsound
