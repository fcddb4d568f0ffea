#include "synthesis/nonlinear/element_kernel.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>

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

}  // namespace shellsound
