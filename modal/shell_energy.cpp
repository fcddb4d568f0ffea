#include "modal/shell_energy.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "common/error.h"
#include "modal/dual.h"
#include "modal/midedge_director.h"

namespace shellsound {

BendingModel parse_bending_model(const std::string& s) {
  if (s == "midedge") return BendingModel::midedge;
  if (s == "hinge") return BendingModel::hinge;
  throw InputError("unknown bending model '" + s + "'",
                   "use 'midedge' (convergent Kirchhoff-Love, the default) or 'hinge' (reference only)");
}
std::string to_string(BendingModel b) { return b == BendingModel::midedge ? "midedge" : "hinge"; }

MembraneModel parse_membrane_model(const std::string& s) {
  if (s.empty() || s == "cst") return MembraneModel::cst;
  if (s == "smoothed") return MembraneModel::smoothed;
  if (s == "curved") return MembraneModel::curved;
  throw InputError("unknown membrane model '" + s + "'",
                   "use 'cst' (constant-strain triangles, the default), 'curved' (quadratic patch through the "
                   "rest curvature) or 'smoothed' (edge-smoothed strain)");
}
std::string to_string(MembraneModel m) {
  return m == MembraneModel::cst ? "cst" : m == MembraneModel::smoothed ? "smoothed" : "curved";
}

MassModel parse_mass_model(const std::string& s) {
  if (s == "lumped") return MassModel::lumped;
  if (s == "consistent") return MassModel::consistent;
  if (s == "averaged") return MassModel::averaged;
  throw InputError("unknown mass model '" + s + "'", "use lumped (default), consistent or averaged");
}
std::string to_string(MassModel m) {
  return m == MassModel::lumped ? "lumped" : m == MassModel::consistent ? "consistent" : "averaged";
}

namespace {

using V3 = Vec3<double>;
V3 row3(const RowMatrixX3d& m, int i) { return {m(i, 0), m(i, 1), m(i, 2)}; }


// Edge values of the second fundamental form from the three mid-edge directors (see header).
template <class S>
void second_form_edge_values(const Vec3<S> x[3], const Vec3<S> d[3], S s[3]) {
  for (int k = 0; k < 3; ++k) {
    const Vec3<S> e = x[(k + 2) % 3] - x[(k + 1) % 3];
    s[k] = 2.0 * dot(e, d[(k + 1) % 3] - d[(k + 2) % 3]);
  }
}

}  // namespace

ShellEnergy::ShellEnergy(const TriMesh& rest_mesh, const Material& material, BendingModel bending,
                         MembraneModel membrane)
    : rest_(rest_mesh), topology_(build_edge_topology(rest_mesh)), material_(material), bending_(bending),
      membrane_(membrane), num_vertices_(rest_mesh.num_vertices()) {
  validate_material(material, true);
  if (membrane_ != MembraneModel::cst && bending_ != BendingModel::midedge)
    throw InputError("the " + to_string(membrane_) + " membrane needs the mid-edge bending model",
                     "use --bending midedge (the default) with --membrane " + to_string(membrane_));
  const double E = material.youngs_modulus, h = material.thickness;
  nu_ = material.poisson_ratio;
  k_membrane_ = E * h / (2 * (1 - nu_ * nu_));
  k_bending_ = E * h * h * h / (24 * (1 - nu_ * nu_));

  const int T = rest_.num_triangles();
  triangles_.resize(T);
  for (int t = 0; t < T; ++t) {
    RestTriangle& r = triangles_[t];
    V3 x[3];
    for (int i = 0; i < 3; ++i) x[i] = row3(rest_.vertices, rest_.triangles(t, i));
    const V3 e1 = x[0] - x[2], e2 = x[1] - x[0];
    Eigen::Matrix2d abar;
    abar << dot(e1, e1), dot(e1, e2), dot(e1, e2), dot(e2, e2);
    r.abar_inv = abar.inverse();
    r.area = 0.5 * norm(cross(e1, e2));
    for (int k = 0; k < 3; ++k) {
      const V3 e = x[(k + 2) % 3] - x[(k + 1) % 3];
      r.s_membrane[k] = dot(e, e);
      const int ge = topology_.triangle_edges[t][k];
      const EdgeTopology::Edge& edge = topology_.edges[ge];
      r.edge[k] = ge;
      r.edge_sign[k] = rest_.triangles(t, (k + 1) % 3) == edge.v0 ? 1.0 : -1.0;
      r.flap[k] = -1;
      if (edge.tri[1] >= 0) {
        const int other = edge.tri[0] == t ? 1 : 0;
        r.flap[k] = rest_.triangles(edge.tri[other], edge.local[other]);
      }
      r.flap_area[k] = 0;
      if (r.flap[k] >= 0) set_flap_unfolding(r, k, x, row3(rest_.vertices, r.flap[k]));
    }
  }
  // Rest curvature edge values, with φ = 0.
  if (bending_ == BendingModel::midedge) {
    for (int t = 0; t < T; ++t) {
      RestTriangle& r = triangles_[t];
      V3 x[3], q[3], d[3];
      for (int i = 0; i < 3; ++i) x[i] = row3(rest_.vertices, rest_.triangles(t, i));
      const V3 n = normalized(cross(x[1] - x[0], x[2] - x[0]));
      for (int k = 0; k < 3; ++k) {
        if (r.flap[k] >= 0) q[k] = row3(rest_.vertices, r.flap[k]);
        r.rest_offset[k] = 0;
        if (r.flap[k] >= 0) {
          // Each face sees the shared director rotated back by ψ̄, the angle of its own rest
          // normal from it about the edge (n = d cos ψ̄ + (t × d) sin ψ̄), so that every rest
          // triangle is flat in its own frame (b̄ = 0) and the surface's curvature lives in the
          // dihedral angles only. Without this, a crease's rest fold becomes a curvature of
          // order θ/h inside its triangles, and stretching them couples into bending with an
          // energy that grows as the mesh is refined: the default can's bottom-edge modes then
          // came out 1-2 % soft at 20k triangles, converging at order 0.4-0.9; with it 0.2 %.
          // On smooth shells both agree (sphere n = 2..8 within 0.01 %).
          const V3 dk = midedge_director<double>(x, n, k, &q[k], 0.0, r.edge_sign[k]);
          const V3 t = normalized(x[(k + 2) % 3] - x[(k + 1) % 3]) * r.edge_sign[k];
          r.rest_offset[k] = std::atan2(dot(n, cross(t, dk)), dot(n, dk));
        }
        d[k] = midedge_director<double>(x, n, k, r.flap[k] >= 0 ? &q[k] : nullptr, 0.0, r.edge_sign[k],
                                        r.rest_offset[k]);
      }
      second_form_edge_values<double>(x, d, r.s_bending);
    }
    if (membrane_ == MembraneModel::curved) set_curved_rest();
  } else {
    for (const auto& e : topology_.edges) {
      if (e.tri[1] < 0) continue;
      RestHinge hg;
      hg.v[0] = e.v0;
      hg.v[1] = e.v1;
      // c must lie in the triangle that traverses v0 -> v1 (so that (a, b, c) is its orientation).
      for (int s = 0; s < 2; ++s) {
        const int t = e.tri[s], l = e.local[s];
        const bool forward = rest_.triangles(t, (l + 1) % 3) == e.v0;
        hg.v[forward ? 2 : 3] = rest_.triangles(t, l);
      }
      const double a1 = 0.5 * norm(cross(row3(rest_.vertices, hg.v[1]) - row3(rest_.vertices, hg.v[0]),
                                         row3(rest_.vertices, hg.v[2]) - row3(rest_.vertices, hg.v[0])));
      const double a2 = 0.5 * norm(cross(row3(rest_.vertices, hg.v[3]) - row3(rest_.vertices, hg.v[0]),
                                         row3(rest_.vertices, hg.v[1]) - row3(rest_.vertices, hg.v[0])));
      const V3 ebar = row3(rest_.vertices, hg.v[1]) - row3(rest_.vertices, hg.v[0]);
      hg.weight = 3 * dot(ebar, ebar) / (a1 + a2);
      hg.theta = 0;
      hinges_.push_back(hg);
    }
    for (size_t h = 0; h < hinges_.size(); ++h) {
      V3 p[4];
      for (int i = 0; i < 4; ++i) p[i] = row3(rest_.vertices, hinges_[h].v[i]);
      const V3 n1 = cross(p[1] - p[0], p[2] - p[0]), n2 = cross(p[3] - p[0], p[1] - p[0]);
      const V3 e = normalized(p[1] - p[0]);
      hinges_[h].theta = std::atan2(dot(cross(n1, n2), e), dot(n1, n2));
    }
  }
}

namespace {
// C[j][i][k]: the coefficient of δ_k d_k in the patch's derivative at edge midpoint j along edge
// direction i, 4 (Δλ_{k+1} λ_{k+2} + λ_{k+1} Δλ_{k+2}) with λ = midpoint j (λ_j = 0, the others
// ½) and Δλ = edge i (−1 at i+1, +1 at i+2). Each entry is 0 or ±2.
struct PatchCoefficients {
  double c[3][3][3];
  PatchCoefficients() {
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
          auto lambda = [&](int m) { return m % 3 == j ? 0.0 : 0.5; };
          auto dlambda = [&](int m) { return m % 3 == (i + 1) % 3 ? -1.0 : m % 3 == (i + 2) % 3 ? 1.0 : 0.0; };
          c[j][i][k] = 4.0 * (dlambda(k + 1) * lambda(k + 2) + lambda(k + 1) * dlambda(k + 2));
        }
  }
};
const PatchCoefficients kPatch;
}  // namespace

void ShellEnergy::set_curved_rest() {
  // Vertex normals per smoothing group: the corners of the triangles around a vertex that are
  // joined through non-crease interior edges share one normal, Σ (a × b)/(|a|²|b|²) over their
  // corners (a, b: the corner's two edges; Max 1999, exact when the ring lies on a sphere).
  const int T = rest_.num_triangles();
  auto corner_id = [](int t, int i) { return 3 * t + i; };
  std::vector<int> parent(3 * T);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> root = [&](int c) { return parent[c] == c ? c : parent[c] = root(parent[c]); };
  std::vector<V3> face_normal(T);
  for (int t = 0; t < T; ++t) {
    V3 x[3];
    for (int i = 0; i < 3; ++i) x[i] = row3(rest_.vertices, rest_.triangles(t, i));
    face_normal[t] = normalized(cross(x[1] - x[0], x[2] - x[0]));
  }
  auto local_index = [&](int t, int v) {
    for (int i = 0; i < 3; ++i)
      if (rest_.triangles(t, i) == v) return i;
    throw NumericalError("curved membrane: vertex " + std::to_string(v) + " not in triangle " + std::to_string(t));
  };
  for (int t = 0; t < T; ++t) {
    RestTriangle& r = triangles_[t];
    for (int k = 0; k < 3; ++k) {
      r.crease[k] = false;
      if (r.flap[k] < 0) continue;
      const EdgeTopology::Edge& edge = topology_.edges[r.edge[k]];
      const int f = edge.tri[0] == t ? edge.tri[1] : edge.tri[0];
      const double c = std::clamp(dot(face_normal[t], face_normal[f]), -1.0, 1.0);
      r.crease[k] = std::acos(c) > kCreaseAngle;
      if (r.crease[k] || f < t) continue;
      for (int v : {edge.v0, edge.v1}) parent[root(corner_id(t, local_index(t, v)))] = root(corner_id(f, local_index(f, v)));
    }
  }
  std::vector<V3> group_normal(3 * T, V3(0.0, 0.0, 0.0));
  for (int t = 0; t < T; ++t) {
    V3 x[3];
    for (int i = 0; i < 3; ++i) x[i] = row3(rest_.vertices, rest_.triangles(t, i));
    for (int i = 0; i < 3; ++i) {
      const V3 a = x[(i + 1) % 3] - x[i], b = x[(i + 2) % 3] - x[i];
      V3& n = group_normal[root(corner_id(t, i))];
      n = n + cross(a, b) * (1.0 / (dot(a, a) * dot(b, b)));
    }
  }
  // Sagittas: the normal section along edge k has curvature κ = ē·(n̄_b − n̄_a)/|ē|², its arc
  // rises δ = κ|ē|²/8 above the chord's midpoint.
  const std::vector<double> zero(21, 0.0);
  for (int t = 0; t < T; ++t) {
    RestTriangle& r = triangles_[t];
    V3 x[3], n[3];
    for (int i = 0; i < 3; ++i) {
      x[i] = row3(rest_.vertices, rest_.triangles(t, i));
      n[i] = normalized(group_normal[root(corner_id(t, i))]);
    }
    for (int k = 0; k < 3; ++k) {
      const V3 e = x[(k + 2) % 3] - x[(k + 1) % 3];
      r.sagitta[k] = dot(e, n[(k + 2) % 3] - n[(k + 1) % 3]) / 8.0;
      r.rest_length[k] = norm(e);
    }
    // The rest patch by the same code as the deformed one, so that its strain is exactly zero at rest.
    Vec3<double> D[3][3];
    curved_patch_tangents<double>(t, zero, D);
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) r.s_patch[j][i] = dot(D[j][i], D[j][i]);
      Eigen::Matrix2d abar;
      abar << r.s_patch[j][1], dot(D[j][1], D[j][2]), dot(D[j][1], D[j][2]), r.s_patch[j][2];
      r.abar_inv_patch[j] = abar.inverse();
    }
  }
}

template <class S>
void ShellEnergy::curved_patch_tangents(int t, const std::vector<S>& local, Vec3<S> D[3][3]) const {
  const RestTriangle& r = triangles_[t];
  auto position = [&](int v, int slot) {
    return Vec3<S>(rest_.vertices(v, 0) + local[slot], rest_.vertices(v, 1) + local[slot + 1],
                   rest_.vertices(v, 2) + local[slot + 2]);
  };
  Vec3<S> x[3];
  for (int i = 0; i < 3; ++i) x[i] = position(rest_.triangles(t, i), 3 * i);
  const Vec3<S> n = normalized(cross(x[1] - x[0], x[2] - x[0]));
  Vec3<S> lift[3], e[3];  // δ_k d_k; the edges
  for (int k = 0; k < 3; ++k) {
    e[k] = x[(k + 2) % 3] - x[(k + 1) % 3];
    // The mean-normal director, midedge_director's m (φ = 0, no rest offset), written out: its
    // rotation by a zero angle cost 15 % of the curved model's assembly. A crease's node rises
    // along this face's normal.
    Vec3<S> d = n;
    if (r.flap[k] >= 0 && !r.crease[k]) {
      const Vec3<S> q = position(r.flap[k], 9 + 3 * k);
      d = normalized(n + normalized(cross(x[(k + 1) % 3] - x[(k + 2) % 3], q - x[(k + 2) % 3])));
    }
    lift[k] = d * (norm(e[k]) * (r.sagitta[k] / r.rest_length[k]));
  }
  // x(λ) = Σ λ_i x_i + Σ_k 4 λ_{k+1} λ_{k+2} δ_k d_k: along edge direction i its derivative is
  // e_i plus the lifts' terms (PatchCoefficients).
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      D[j][i] = e[i];
      for (int k = 0; k < 3; ++k)
        if (kPatch.c[j][i][k] != 0.0) D[j][i] = D[j][i] + lift[k] * kPatch.c[j][i][k];
    }
}

void ShellEnergy::set_flap_unfolding(RestTriangle& r, int k, const Vec3<double> x[3], const Vec3<double>& q) {
  // Edge k in the plane: x_{k+1} at the origin, x_{k+2} at (L, 0), x_k at (a, b) with b > 0 and
  // the flap unfolded to (c, -d). A tangent vector u = α ē + β ḡ_1 of F has
  // E_F(u, u) = α² E(e,e) + 2αβ E(e,g_1) + β² E(g_1,g_1), and g_2 = g_1 - e gives
  // 2 E(e, g_1) = E(g_1,g_1) + E(e,e) - E(g_2,g_2).
  const V3 A = x[(k + 1) % 3], B = x[(k + 2) % 3], C = x[k];
  const double L = norm(B - A);
  const V3 t = (B - A) * (1.0 / L);
  const double a = dot(C - A, t), b = norm((C - A) - t * a);
  const double c = dot(q - A, t), d = norm((q - A) - t * c);
  r.flap_area[k] = 0.5 * L * d;
  r.s_flap[k][0] = dot(q - A, q - A);
  r.s_flap[k][1] = dot(q - B, q - B);
  double P[3][2];
  P[k][0] = a, P[k][1] = b;
  P[(k + 1) % 3][0] = 0, P[(k + 1) % 3][1] = 0;
  P[(k + 2) % 3][0] = L, P[(k + 2) % 3][1] = 0;
  for (int j = 0; j < 3; ++j) {
    const double ux = P[(j + 2) % 3][0] - P[(j + 1) % 3][0], uy = P[(j + 2) % 3][1] - P[(j + 1) % 3][1];
    const double beta = -uy / d, alpha = (ux - beta * c) / L;
    r.flap_to_triangle[k][j][0] = alpha * alpha + alpha * beta;
    r.flap_to_triangle[k][j][1] = beta * beta + alpha * beta;
    r.flap_to_triangle[k][j][2] = -alpha * beta;
  }
}

int ShellEnergy::num_dofs() const {
  return 3 * num_vertices_ + (bending_ == BendingModel::midedge ? num_edges() : 0);
}
int ShellEnergy::num_elements() const { return rest_.num_triangles() + int(hinges_.size()); }

std::vector<int> ShellEnergy::triangle_dofs(int t) const {
  const RestTriangle& r = triangles_[t];
  const bool midedge = bending_ == BendingModel::midedge;
  std::vector<int> dofs(midedge ? 21 : 9, -1);
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c) dofs[3 * i + c] = 3 * rest_.triangles(t, i) + c;
  if (!midedge) return dofs;
  for (int k = 0; k < 3; ++k) {
    if (r.flap[k] >= 0)
      for (int c = 0; c < 3; ++c) dofs[9 + 3 * k + c] = 3 * r.flap[k] + c;
    dofs[18 + k] = 3 * num_vertices_ + r.edge[k];
  }
  return dofs;
}

std::vector<int> ShellEnergy::hinge_dofs(int h) const {
  std::vector<int> dofs(12);
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) dofs[3 * i + c] = 3 * hinges_[h].v[i] + c;
  return dofs;
}

std::vector<int> ShellEnergy::element_dofs(int e) const {
  return e < rest_.num_triangles() ? triangle_dofs(e) : hinge_dofs(e - rest_.num_triangles());
}

template <class S>
S ShellEnergy::triangle_membrane(int t, const std::vector<S>& local) const {
  const RestTriangle& r = triangles_[t];
  Vec3<S> x[3];
  for (int i = 0; i < 3; ++i) {
    const int v = rest_.triangles(t, i);
    x[i] = Vec3<S>(rest_.vertices(v, 0) + local[3 * i], rest_.vertices(v, 1) + local[3 * i + 1],
                   rest_.vertices(v, 2) + local[3 * i + 2]);
  }
  // Green strain E = ½ ā⁻¹ (a - ā): edge values ½(|e_k|² - |ē_k|²).
  S ds[3];
  for (int k = 0; k < 3; ++k) {
    const Vec3<S> e = x[(k + 2) % 3] - x[(k + 1) % 3];
    ds[k] = 0.5 * (dot(e, e) - r.s_membrane[k]);
  }
  if (membrane_ == MembraneModel::cst) return (k_membrane_ * r.area) * edge_form_energy(ds, r.abar_inv, nu_);
  if (membrane_ == MembraneModel::curved) {
    // The patch's Green strain at the three edge midpoints, Ā/3 each (header).
    Vec3<S> D[3][3];
    curved_patch_tangents<S>(t, local, D);
    S w = 0.0;
    for (int j = 0; j < 3; ++j) {
      S dj[3];
      for (int i = 0; i < 3; ++i) dj[i] = 0.5 * (dot(D[j][i], D[j][i]) - r.s_patch[j][i]);
      w = w + edge_form_energy(dj, r.abar_inv_patch[j], nu_);
    }
    return (k_membrane_ * r.area / 3.0) * w;
  }
  // Edge-smoothed: Ā_T/3 ψ(Ē_k) at each edge (header).
  S w = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (r.flap[k] < 0) {
      w = w + edge_form_energy(ds, r.abar_inv, nu_);
      continue;
    }
    const int f = 9 + 3 * k;
    const Vec3<S> q(rest_.vertices(r.flap[k], 0) + local[f], rest_.vertices(r.flap[k], 1) + local[f + 1],
                    rest_.vertices(r.flap[k], 2) + local[f + 2]);
    const Vec3<S> g1 = q - x[(k + 1) % 3], g2 = q - x[(k + 2) % 3];
    const S flap_values[3] = {ds[k], 0.5 * (dot(g1, g1) - r.s_flap[k][0]), 0.5 * (dot(g2, g2) - r.s_flap[k][1])};
    const double wt = r.area / (r.area + r.flap_area[k]), wf = 1.0 - wt;
    S smoothed[3];
    for (int j = 0; j < 3; ++j) {
      const double* c = r.flap_to_triangle[k][j];
      smoothed[j] = wt * ds[j] + wf * (c[0] * flap_values[0] + c[1] * flap_values[1] + c[2] * flap_values[2]);
    }
    w = w + edge_form_energy(smoothed, r.abar_inv, nu_);
  }
  return (k_membrane_ * r.area / 3.0) * w;
}

template <class S>
S ShellEnergy::triangle_bending(int t, const std::vector<S>& local) const {
  const RestTriangle& r = triangles_[t];
  auto position = [&](int v, int slot) {
    return Vec3<S>(rest_.vertices(v, 0) + local[slot], rest_.vertices(v, 1) + local[slot + 1],
                   rest_.vertices(v, 2) + local[slot + 2]);
  };
  Vec3<S> x[3], q[3], d[3];
  for (int i = 0; i < 3; ++i) x[i] = position(rest_.triangles(t, i), 3 * i);
  const Vec3<S> n = normalized(cross(x[1] - x[0], x[2] - x[0]));
  for (int k = 0; k < 3; ++k) {
    if (r.flap[k] >= 0) q[k] = position(r.flap[k], 9 + 3 * k);
    d[k] = midedge_director<S>(x, n, k, r.flap[k] >= 0 ? &q[k] : nullptr, local[18 + k], r.edge_sign[k],
                               r.rest_offset[k]);
  }
  S s[3];
  second_form_edge_values<S>(x, d, s);
  S ds[3];
  for (int k = 0; k < 3; ++k) ds[k] = s[k] - r.s_bending[k];
  return (k_bending_ * r.area) * edge_form_energy(ds, r.abar_inv, nu_);
}

template <class S>
S ShellEnergy::hinge_bending(int h, const std::vector<S>& local) const {
  const RestHinge& hg = hinges_[h];
  Vec3<S> p[4];
  for (int i = 0; i < 4; ++i)
    p[i] = Vec3<S>(rest_.vertices(hg.v[i], 0) + local[3 * i], rest_.vertices(hg.v[i], 1) + local[3 * i + 1],
                   rest_.vertices(hg.v[i], 2) + local[3 * i + 2]);
  const Vec3<S> n1 = cross(p[1] - p[0], p[2] - p[0]), n2 = cross(p[3] - p[0], p[1] - p[0]);
  const Vec3<S> e = normalized(p[1] - p[0]);
  const S theta = atan2_ad(dot(cross(n1, n2), e), dot(n1, n2));
  const S dtheta = theta - hg.theta;
  return (k_bending_ * hg.weight) * (dtheta * dtheta);
}

template <class S>
S ShellEnergy::element_energy_local(int e, const std::vector<S>& local) const {
  const int T = rest_.num_triangles();
  if (e >= T) return hinge_bending<S>(e - T, local);
  S w = triangle_membrane<S>(e, local);
  if (bending_ == BendingModel::midedge) w = w + triangle_bending<S>(e, local);
  return w;
}

template <class S>
std::vector<S> ShellEnergy::gather(const Eigen::VectorXd& q, const std::vector<int>& dofs) const {
  std::vector<S> local(dofs.size());
  for (size_t i = 0; i < dofs.size(); ++i) {
    const double value = dofs[i] >= 0 ? q[dofs[i]] : 0.0;
    if constexpr (std::is_same_v<S, double>) local[i] = value;
    else local[i] = S::variable(value, int(i));
  }
  return local;
}

namespace {
// Runs `body` with the element's local variables as Dual types of the right fixed size.
template <template <int> class D, class F>
void with_local_size(size_t n, F&& body) {
  switch (n) {
    case 9: body(D<9>{}); break;
    case 12: body(D<12>{}); break;
    case 21: body(D<21>{}); break;
    default: throw NumericalError("shell energy: unexpected element size " + std::to_string(n));
  }
}
}  // namespace

double ShellEnergy::element_energy(int e, const Eigen::VectorXd& q) const {
  const auto dofs = element_dofs(e);
  return element_energy_local<double>(e, gather<double>(q, dofs));
}

Eigen::VectorXd ShellEnergy::element_gradient(int e, const Eigen::VectorXd& q) const {
  const auto dofs = element_dofs(e);
  Eigen::VectorXd g(dofs.size());
  with_local_size<Dual1>(dofs.size(), [&](auto tag) {
    using D = decltype(tag);
    const D w = element_energy_local<D>(e, gather<D>(q, dofs));
    g = w.g;
  });
  return g;
}

double ShellEnergy::energy(const Eigen::VectorXd& q) const {
  double w = 0;
  for (int e = 0; e < num_elements(); ++e) w += element_energy(e, q);
  return w;
}

double ShellEnergy::membrane_energy(const Eigen::VectorXd& q) const {
  double w = 0;
  for (int t = 0; t < rest_.num_triangles(); ++t) w += triangle_membrane<double>(t, gather<double>(q, triangle_dofs(t)));
  return w;
}
double ShellEnergy::bending_energy(const Eigen::VectorXd& q) const { return energy(q) - membrane_energy(q); }

Eigen::VectorXd ShellEnergy::gradient(const Eigen::VectorXd& q) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(num_dofs());
  for (int e = 0; e < num_elements(); ++e) {
    const auto dofs = element_dofs(e);
    const Eigen::VectorXd ge = element_gradient(e, q);
    for (size_t i = 0; i < dofs.size(); ++i)
      if (dofs[i] >= 0) g[dofs[i]] += ge[i];
  }
  return g;
}

Eigen::SparseMatrix<double> ShellEnergy::hessian(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Triplet<double>> triplets;
  for (int e = 0; e < num_elements(); ++e) {
    const auto dofs = element_dofs(e);
    with_local_size<Dual2>(dofs.size(), [&](auto tag) {
      using D = decltype(tag);
      const D w = element_energy_local<D>(e, gather<D>(q, dofs));
      for (size_t i = 0; i < dofs.size(); ++i)
        for (size_t j = 0; j < dofs.size(); ++j)
          if (dofs[i] >= 0 && dofs[j] >= 0 && w.h(i, j) != 0.0) triplets.emplace_back(dofs[i], dofs[j], w.h(i, j));
    });
  }
  Eigen::SparseMatrix<double> H(num_dofs(), num_dofs());
  H.setFromTriplets(triplets.begin(), triplets.end());
  return H;
}

Eigen::SparseMatrix<double> ShellEnergy::rest_stiffness() const {
  // The Hessian at q = 0. The strains vanish there exactly (they are computed by the same
  // operations as their rest values), so this is Σ Jᵀ (∇²_s W) J, symmetric and PSD; the
  // symmetrization only removes roundoff.
  Eigen::SparseMatrix<double> H = hessian(Eigen::VectorXd::Zero(num_dofs()));
  Eigen::SparseMatrix<double> Ht = H.transpose();
  return 0.5 * (H + Ht);
}

Eigen::SparseMatrix<double> ShellEnergy::mass_matrix(MassModel model) const {
  // Consistent P1 triangle mass ρhĀ/12 (1 + δ_ij); lumped is its row sum ρhĀ/3 on the diagonal.
  const double consistent_weight = model == MassModel::lumped ? 0.0 : model == MassModel::consistent ? 1.0 : 0.5;
  const double rho_h = material_.density * material_.thickness;
  std::vector<Eigen::Triplet<double>> triplets;
  for (int t = 0; t < rest_.num_triangles(); ++t) {
    const double m = rho_h * triangles_[t].area / 12.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double value =
            consistent_weight * m * (i == j ? 2.0 : 1.0) + (1 - consistent_weight) * (i == j ? 4.0 * m : 0.0);
        if (value == 0) continue;
        for (int c = 0; c < 3; ++c)
          triplets.emplace_back(3 * rest_.triangles(t, i) + c, 3 * rest_.triangles(t, j) + c, value);
      }
  }
  Eigen::SparseMatrix<double> M(num_dofs(), num_dofs());
  M.setFromTriplets(triplets.begin(), triplets.end());
  return M;
}

Eigen::MatrixXd ShellEnergy::rigid_motions() const {
  // Connected pieces (through shared edges), each with its own six rigid motions.
  std::vector<int> parent(num_vertices_);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> root = [&](int v) { return parent[v] == v ? v : parent[v] = root(parent[v]); };
  for (const auto& e : topology_.edges) parent[root(e.v0)] = root(e.v1);
  std::vector<int> piece(num_vertices_, -1), piece_of_root(num_vertices_, -1);
  int pieces = 0;
  for (int v = 0; v < num_vertices_; ++v) {
    const int r = root(v);
    if (piece_of_root[r] < 0) piece_of_root[r] = pieces++;
    piece[v] = piece_of_root[r];
  }
  std::vector<Eigen::Vector3d> centroid(pieces, Eigen::Vector3d::Zero());
  std::vector<int> count(pieces, 0);
  for (int v = 0; v < num_vertices_; ++v) centroid[piece[v]] += rest_.vertices.row(v).transpose(), ++count[piece[v]];
  for (int p = 0; p < pieces; ++p) centroid[p] /= count[p];

  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(num_dofs(), 6 * pieces);
  for (int v = 0; v < num_vertices_; ++v) {
    const int p = piece[v];
    const Eigen::Vector3d x = rest_.vertices.row(v).transpose() - centroid[p];
    for (int c = 0; c < 3; ++c) R(3 * v + c, 6 * p + c) = 1.0;
    for (int a = 0; a < 3; ++a) R.block<3, 1>(3 * v, 6 * p + 3 + a) = Eigen::Vector3d::Unit(a).cross(x);
  }
  return R;
}

}  // namespace shellsound
