#include "validation/solid_validation.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include <sys/resource.h>

#include "acoustics/spherical_functions.h"
#include "common/log.h"
#include "meshes/generators.h"
#include "meshes/mesh_checks.h"
#include "modal/eigen_solve.h"
#include "modal/object_modes.h"
#include "modal/solid_modes.h"

namespace shellsound {

namespace {
constexpr double kPi = 3.141592653589793238462643383279502884;
// A mode belongs to a family when this fraction of its (vertex-lumped) mass norm lies in the
// family's fields; the captured fractions are reported next to every match.
constexpr double kIdentifyFraction = 0.9;
}  // namespace

// ---------------------------------------------------------------------------------------------
// References
// ---------------------------------------------------------------------------------------------

std::vector<double> timoshenko_free_free_hz(const Material& m, double L, double b, double h, int count) {
  // A 1-D Timoshenko FE model, converged far below the 3-D tolerances: linear w and ψ on n
  // elements, shear strain γ = w' − ψ integrated at the midpoint (the standard locking-free
  // choice; error O(l_e²) with l_e = L/n), consistent mass for ρA ẅ and ρI ψ̈. Shooting on the
  // 4-state ODE instead loses the bending solutions under the e^{L sqrt(κGA/EI)} growth of the
  // shear ones, hence the FE model. The two rigid motions (w = 1; w = x, ψ = 1) are deflated.
  const int n = 1000;
  const double E = m.youngs_modulus, nu = m.poisson_ratio, rho = m.density, G = E / (2 * (1 + nu));
  const double kappa = 10 * (1 + nu) / (12 + 11 * nu), A = b * h, I = b * h * h * h / 12, le = L / n;
  std::vector<Eigen::Triplet<double>> kt, mt;
  for (int e = 0; e < n; ++e) {
    const int d[4] = {2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3};  // w1, ψ1, w2, ψ2
    const double bs[4] = {-1 / le, -0.5, 1 / le, -0.5};         // γ = (w2 − w1)/l_e − (ψ1 + ψ2)/2
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) kt.emplace_back(d[i], d[j], kappa * G * A * le * bs[i] * bs[j]);
    const double kb = E * I / le;  // ∫ EI ψ'²
    kt.emplace_back(d[1], d[1], kb), kt.emplace_back(d[3], d[3], kb);
    kt.emplace_back(d[1], d[3], -kb), kt.emplace_back(d[3], d[1], -kb);
    for (int k : {0, 1}) {  // ρA (w) and ρI (ψ), consistent: l_e/6 [[2, 1], [1, 2]]
      const double c = (k == 0 ? rho * A : rho * I) * le / 6;
      mt.emplace_back(d[k], d[k], 2 * c), mt.emplace_back(d[k + 2], d[k + 2], 2 * c);
      mt.emplace_back(d[k], d[k + 2], c), mt.emplace_back(d[k + 2], d[k], c);
    }
  }
  const int N = 2 * (n + 1);
  Eigen::SparseMatrix<double> K(N, N), M(N, N);
  K.setFromTriplets(kt.begin(), kt.end());
  M.setFromTriplets(mt.begin(), mt.end());
  Eigen::MatrixXd rigid = Eigen::MatrixXd::Zero(N, 2);
  for (int i = 0; i <= n; ++i) {
    rigid(2 * i, 0) = 1;
    rigid(2 * i, 1) = i * le / L;
    rigid(2 * i + 1, 1) = 1 / L;
  }
  EigenSolveOptions o;
  o.num_modes = count;
  o.expected_rigid_modes = 2;
  o.progress = false;
  const EigenSolveResult r = solve_generalized_modes(K, M, rigid, o);
  std::vector<double> f;
  for (int i = 0; i < count; ++i) f.push_back(std::sqrt(r.eigenvalues[i]) / (2 * kPi));
  return f;
}

std::vector<double> euler_bernoulli_free_free_hz(const Material& m, double L, double h, int count) {
  static const double beta_L[] = {4.730040745, 7.853204624, 10.995607838, 14.137165491, 17.278759657, 20.420352246};
  std::vector<double> f;
  for (int i = 0; i < count; ++i) {
    const double bl = i < 6 ? beta_L[i] : (2 * i + 3) * kPi / 2;
    // I/A = h²/12
    f.push_back(bl * bl * std::sqrt(m.youngs_modulus * h * h / 12 / (m.density * std::pow(L, 4))) / (2 * kPi));
  }
  return f;
}

double axial_bar_hz(const Material& m, double L, int n) { return n / (2 * L) * std::sqrt(m.youngs_modulus / m.density); }

double saint_venant_beta(double r) {
  // J = β b h³ with β = (1/3) [1 − (192/π⁵)(h/b) Σ_{k odd} tanh(kπ b/(2h)) / k⁵]  (Timoshenko &
  // Goodier, torsion of a rectangle; r = b/h ≥ 1).
  double s = 0;
  for (int k = 1; k < 200; k += 2) s += std::tanh(k * kPi * r / 2) / std::pow(k, 5);
  return (1 - 192 / std::pow(kPi, 5) / r * s) / 3;
}

double torsion_bar_hz(const Material& m, double L, double b, double h, int n) {
  const double G = m.youngs_modulus / (2 * (1 + m.poisson_ratio));
  const double bb = std::max(b, h), hh = std::min(b, h);
  const double J = saint_venant_beta(bb / hh) * bb * hh * hh * hh, Ip = b * h * (b * b + h * h) / 12;
  return n / (2 * L) * std::sqrt(G * J / (m.density * Ip));
}

double sphere_t2_omega_a_over_cs() {
  // (n − 1) j_n(x) − x j_{n+1}(x) = 0 with n = 2 (formulas.md §4.5), j_n by upward recurrence
  // (stable here, x > n), bisection on [2, 3].
  auto g = [](double x) {
    const double j0 = std::sin(x) / x, j1 = std::sin(x) / (x * x) - std::cos(x) / x;
    const double j2 = 3 / x * j1 - j0, j3 = 5 / x * j2 - j1;
    return j2 - x * j3;
  };
  double lo = 2, hi = 3;
  if (g(lo) * g(hi) > 0) throw std::logic_error("sphere_t2_omega_a_over_cs: no bracket");
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

double sphere_s2_omega_a_over_cs(double nu) {
  // formulas.md §4.5 (traction-free determinant): ν = 0.25, 0.29, 0.30.
  static const double table[][2] = {{0.25, 2.6399}, {0.29, 2.6450}, {0.30, 2.6462}};
  for (int i = 0; i < 2; ++i)
    if (nu >= table[i][0] - 1e-12 && nu <= table[i + 1][0] + 1e-12) {
      const double t = (nu - table[i][0]) / (table[i + 1][0] - table[i][0]);
      return table[i][1] + t * (table[i + 1][1] - table[i][1]);
    }
  throw std::invalid_argument("sphere_s2_omega_a_over_cs: tabulated for 0.25 <= nu <= 0.30 only");
}

TriMesh make_box_surface(double L, double b, double h, double spacing) {
  const int n[3] = {std::max(1, int(std::lround(L / spacing))), std::max(1, int(std::lround(b / spacing))),
                    std::max(1, int(std::lround(h / spacing)))};
  const double lo[3] = {0, -b / 2, -h / 2}, size[3] = {L, b, h};
  std::map<std::array<int, 3>, int> index;
  std::vector<Eigen::Vector3d> X;
  auto vertex = [&](const std::array<int, 3>& l) {
    auto it = index.find(l);
    if (it != index.end()) return it->second;
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) x[k] = lo[k] + size[k] * l[size_t(k)] / n[k];
    X.push_back(x);
    return index[l] = int(X.size()) - 1;
  };
  std::vector<std::array<int, 3>> tris;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, c = (axis + 2) % 3;  // (a, c, axis) is right-handed
      for (int i = 0; i < n[a]; ++i)
        for (int j = 0; j < n[c]; ++j) {
          std::array<int, 4> q;
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> l;
            l[size_t(axis)] = side * n[axis];
            l[size_t(a)] = i + ((k == 1 || k == 2) ? 1 : 0);
            l[size_t(c)] = j + (k >= 2 ? 1 : 0);
            q[size_t(k)] = vertex(l);
          }
          // q = (00, 10, 11, 01) counter-clockwise about +axis; flip on the low side.
          std::array<std::array<int, 3>, 2> t = ((i + j) % 2 == 0)
                                                    ? std::array<std::array<int, 3>, 2>{{{q[0], q[1], q[2]}, {q[0], q[2], q[3]}}}
                                                    : std::array<std::array<int, 3>, 2>{{{q[0], q[1], q[3]}, {q[1], q[2], q[3]}}};
          for (auto& tri : t) {
            if (side == 0) std::swap(tri[1], tri[2]);
            tris.push_back(tri);
          }
        }
    }
  TriMesh m;
  m.vertices.resize(Eigen::Index(X.size()), 3);
  for (size_t v = 0; v < X.size(); ++v) m.vertices.row(Eigen::Index(v)) = X[v].transpose();
  m.triangles.resize(Eigen::Index(tris.size()), 3);
  for (size_t t = 0; t < tris.size(); ++t)
    for (int i = 0; i < 3; ++i) m.triangles(Eigen::Index(t), i) = tris[t][size_t(i)];
  return m;
}

TetMesh make_box_tet_mesh(double L, double b, double h, int n) {
  const double s = h / n;
  const int nx = std::max(1, int(std::lround(L / s))), ny = std::max(1, int(std::lround(b / s))), nz = n;
  auto id = [&](int i, int j, int k) { return (long long)((k * (ny + 1) + j) * (nx + 1) + i); };
  const long long nv = (long long)(nx + 1) * (ny + 1) * (nz + 1);
  RowMatrixX3d X(nv, 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) X.row(id(i, j, k)) << L * i / nx, -b / 2 + b * j / ny, -h / 2 + h * k / nz;
  std::vector<std::array<long long, 4>> tets;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& p : perms) {
          // The path 000 → e_a → e_a + e_b → 111 through the cube (Kuhn / Freudenthal).
          int c[3] = {0, 0, 0};
          std::array<long long, 4> t;
          t[0] = id(i, j, k);
          for (int step = 0; step < 3; ++step) {
            c[p[step]] = 1;
            t[size_t(step + 1)] = id(i + c[0], j + c[1], k + c[2]);
          }
          const Eigen::Vector3d x0 = X.row(t[0]);
          const double det = (X.row(t[1]).transpose() - x0).dot((X.row(t[2]).transpose() - x0).cross(X.row(t[3]).transpose() - x0));
          if (det < 0) std::swap(t[2], t[3]);
          tets.push_back(t);
        }
  // Boundary faces (in one tetrahedron only), outward: ((b − a) × (c − a)) · (a − d) > 0.
  std::map<std::array<long long, 3>, std::pair<int, std::array<long long, 4>>> faces;
  for (const auto& t : tets)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<long long, 3> f;
      int q = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[size_t(q++)] = t[size_t(i)];
      std::array<long long, 3> key = f;
      std::sort(key.begin(), key.end());
      auto& e = faces[key];
      ++e.first;
      e.second = {f[0], f[1], f[2], t[size_t(skip)]};
    }
  std::vector<std::array<long long, 3>> surface;
  for (const auto& [key, e] : faces)
    if (e.first == 1) {
      std::array<long long, 3> f{e.second[0], e.second[1], e.second[2]};
      const Eigen::Vector3d a = X.row(f[0]), bb = X.row(f[1]), c = X.row(f[2]), d = X.row(e.second[3]);
      if ((bb - a).cross(c - a).dot(a - d) < 0) std::swap(f[1], f[2]);
      surface.push_back(f);
    }
  // Surface vertices first.
  std::vector<long long> new_index(size_t(nv), -1);
  long long next = 0;
  for (const auto& f : surface)
    for (long long v : f)
      if (new_index[size_t(v)] < 0) new_index[size_t(v)] = next++;
  TetMesh m;
  m.num_surface_vertices = int(next);
  for (long long v = 0; v < nv; ++v)
    if (new_index[size_t(v)] < 0) new_index[size_t(v)] = next++;
  m.vertices.resize(nv, 3);
  for (long long v = 0; v < nv; ++v) m.vertices.row(new_index[size_t(v)]) = X.row(v);
  m.tetrahedra.resize(Eigen::Index(tets.size()), 4);
  for (size_t t = 0; t < tets.size(); ++t)
    for (int i = 0; i < 4; ++i) m.tetrahedra(Eigen::Index(t), i) = new_index[size_t(tets[t][size_t(i)])];
  m.surface_triangles.resize(Eigen::Index(surface.size()), 3);
  for (size_t t = 0; t < surface.size(); ++t)
    for (int i = 0; i < 3; ++i) m.surface_triangles(Eigen::Index(t), i) = int(new_index[size_t(surface[t][size_t(i)])]);
  m.num_volumes = 1;
  m.min_wall_thickness = h;
  m.max_edge_length = s;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Identification by shape
// ---------------------------------------------------------------------------------------------

namespace {

// Vertex-lumped mass: ρ V_e / 4 to each vertex of each tetrahedron.
Eigen::VectorXd vertex_weights(const ModalModel& model, double* volume) {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(model.mesh.num_vertices());
  *volume = 0;
  for (Eigen::Index t = 0; t < model.tetrahedra.rows(); ++t) {
    const Eigen::Vector3d x0 = model.mesh.vertices.row(model.tetrahedra(t, 0));
    const double V = std::abs((model.mesh.vertices.row(model.tetrahedra(t, 1)).transpose() - x0)
                                  .dot((model.mesh.vertices.row(model.tetrahedra(t, 2)).transpose() - x0)
                                           .cross(model.mesh.vertices.row(model.tetrahedra(t, 3)).transpose() - x0))) / 6;
    *volume += V;
    for (int i = 0; i < 4; ++i) w[model.tetrahedra(t, i)] += model.material.density * V / 4;
  }
  return w;
}

// Fraction of ‖φ‖²_W in span(B): ‖P φ‖²_W / ‖φ‖²_W, least squares in the W-weighted norm.
// B: [3N, k] with rows v*3 + component.
double captured_fraction(const RowMatrixX3d& phi, const Eigen::VectorXd& w, const Eigen::MatrixXd& B) {
  const Eigen::Index N = phi.rows();
  Eigen::VectorXd y(3 * N);
  Eigen::MatrixXd A(3 * N, B.cols());
  for (Eigen::Index v = 0; v < N; ++v)
    for (int c = 0; c < 3; ++c) {
      const double s = std::sqrt(w[v]);
      y[3 * v + c] = s * phi(v, c);
      A.row(3 * v + c) = s * B.row(3 * v + c);
    }
  for (Eigen::Index j = 0; j < A.cols(); ++j) {  // column scaling for the QR's rank decision
    const double nj = A.col(j).norm();
    if (nj > 0) A.col(j) /= nj;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::VectorXd fit = A * qr.solve(y);
  return fit.squaredNorm() / y.squaredNorm();
}

// Bar fields along x ∈ [0, L], ξ = 2x/L − 1, Legendre P_0..P_K(ξ) (normalized, P̄_k^0 ∝ P_k, from
// acoustics/spherical_functions.h; only their span matters to captured_fraction):
//   bending across h: (0, 0, P_k);  axial: (P_k, 0, 0);  torsion: P_k (0, −z, y).
Eigen::MatrixXd bar_fields(const RowMatrixX3d& X, double L, const std::string& family, int K = 12) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * X.rows(), K + 1);
  for (Eigen::Index v = 0; v < X.rows(); ++v) {
    const std::vector<double> legendre = acoustics::normalized_legendre_table(K, 2 * X(v, 0) / L - 1);
    for (int k = 0; k <= K; ++k) {
      const double p = legendre[size_t(k * (k + 1) / 2)];
      if (family == "bending") B(3 * v + 2, k) = p;
      else if (family == "axial") B(3 * v + 0, k) = p;
      else {
        B(3 * v + 1, k) = -X(v, 2) * p;
        B(3 * v + 2, k) = X(v, 1) * p;
      }
    }
  }
  return B;
}

// Sphere fields of degree 2 about c, radius a: with P the five harmonic quadratics,
//   toroidal (T₂): (r/a)^{2j} x × ∇P;   spheroidal (S₂): (r/a)^{2j} ∇P and (r/a)^{2j} P x / a², j = 0..3.
Eigen::MatrixXd sphere_fields(const RowMatrixX3d& X, const Eigen::Vector3d& c, double a, bool toroidal) {
  const int J = 4, per = toroidal ? 5 : 10;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * X.rows(), J * per);
  for (Eigen::Index v = 0; v < X.rows(); ++v) {
    const Eigen::Vector3d x = (X.row(v).transpose() - c) / a;
    const double r2 = x.squaredNorm();
    const Eigen::Vector3d grad[5] = {{x.y(), x.x(), 0}, {0, x.z(), x.y()}, {x.z(), 0, x.x()}, {2 * x.x(), -2 * x.y(), 0},
                                     {-2 * x.x(), -2 * x.y(), 4 * x.z()}};
    const double P[5] = {x.x() * x.y(), x.y() * x.z(), x.z() * x.x(), x.x() * x.x() - x.y() * x.y(),
                         2 * x.z() * x.z() - x.x() * x.x() - x.y() * x.y()};
    for (int j = 0; j < J; ++j) {
      const double rj = std::pow(r2, j);
      for (int p = 0; p < 5; ++p) {
        if (toroidal) {
          B.block(3 * v, j * per + p, 3, 1) = rj * x.cross(grad[p]);
        } else {
          B.block(3 * v, j * per + p, 3, 1) = rj * grad[p];
          B.block(3 * v, j * per + 5 + p, 3, 1) = rj * P[p] * x;
        }
      }
    }
  }
  return B;
}

// Assigns orders 1.. to the modes of one family (in ascending frequency) and compares them.
void match_family(const ModalModel& model, const std::vector<double>& captured, const std::string& family,
                  const std::vector<double>& reference_hz, std::vector<ModeMatch>* out) {
  int order = 0;
  for (int i = 0; i < model.num_modes() && order < int(reference_hz.size()); ++i) {
    if (captured[size_t(i)] < kIdentifyFraction) continue;
    ModeMatch m;
    m.family = family;
    m.order = order + 1;
    m.mode = i;
    m.captured = captured[size_t(i)];
    m.reference_hz = reference_hz[size_t(order)];
    m.computed_hz = model.frequency_hz(i);
    m.error = m.computed_hz / m.reference_hz - 1;
    out->push_back(m);
    ++order;
  }
  for (; order < int(reference_hz.size()); ++order) {
    ModeMatch m;
    m.family = family;
    m.order = order + 1;
    m.reference_hz = reference_hz[size_t(order)];
    m.error = std::numeric_limits<double>::infinity();
    out->push_back(m);
  }
}

void fill_common(SolidCheck* c, const ModalModel& model, const TetMesh& tet, const ObjectModesReport& rep,
                 double mesh_seconds, double solve_seconds) {
  c->tetrahedra = tet.tetrahedra.rows();
  c->unknowns = rep.unknowns;
  c->rigid_modes_removed = model.rigid_modes_removed;
  c->max_residual = model.residuals.size() ? model.residuals.maxCoeff() : 0;
  c->min_wall_thickness = tet.min_wall_thickness;
  c->mesh_seconds = mesh_seconds;
  c->solve_seconds = solve_seconds;
  double volume = 0;
  vertex_weights(model, &volume);
  c->mass_error = rep.total_mass / (model.material.density * volume) - 1;
  for (int i = 0; i < model.num_modes(); ++i) c->frequencies_hz.push_back(model.frequency_hz(i));
}

struct Solved {
  ModalModel model;
  ObjectModesReport report;  // report.tetrahedra: the mesh
  double mesh_seconds = 0, solve_seconds = 0;
};

// The closed surface's solid through the one way to compute modes (modal/object_modes.h).
Solved mesh_and_solve(const TriMesh& surface, double max_edge, int fe_degree, int modes, const Material& mat,
                      const std::string& name, int elements_through = 2) {
  Solved s;
  ObjectModesOptions o;
  o.solid = true;
  o.source = name;
  o.fe_degree = fe_degree;
  o.tetrahedra.max_edge_length = max_edge;
  o.tetrahedra.min_elements_through_thickness = elements_through;
  o.solve.num_modes = modes;
  o.solve.progress = false;
  // The inertia count (one CHOLMOD simplicial LDLᵀ of K − λ_max M) costs about ten times the
  // supernodal factorization on 3-D P2 meshes (measured: 100 s against 9.5 s at 110k unknowns);
  // the studies identify every mode they use by shape instead.
  o.solve.verify_count = false;
  const double t0 = wall_seconds();
  s.model = compute_object_modes(surface, true, mat, o, &s.report);
  s.mesh_seconds = s.report.mesh_seconds;
  s.solve_seconds = wall_seconds() - t0 - s.mesh_seconds;
  return s;
}

}  // namespace

const ModeMatch* SolidCheck::find(const std::string& family, int order) const {
  for (const auto& m : matches)
    if (m.family == family && m.order == order) return &m;
  return nullptr;
}

SolidCheck check_free_bar(const BarSpec& spec) {
  const Material mat = load_material(spec.material);
  const double max_edge = spec.keep_surface_grid ? spec.spacing * std::sqrt(2.0) * (1 + 1e-9) : spec.spacing;
  const Solved s = mesh_and_solve(make_box_surface(spec.length, spec.width, spec.thickness, spec.spacing), max_edge,
                                  spec.fe_degree, spec.modes, mat, "bar", spec.keep_surface_grid ? 1 : spec.elements_through);
  SolidCheck c;
  char name[160];
  std::snprintf(name, sizeof name, "%s bar %.3g x %.3g x %.3g m, spacing %.3g m, P%d", spec.material.c_str(),
                spec.length, spec.width, spec.thickness, spec.spacing, spec.fe_degree);
  c.name = name;
  c.fe_degree = spec.fe_degree;
  c.spacing = spec.spacing;
  fill_common(&c, s.model, s.report.tetrahedra, s.report, s.mesh_seconds, s.solve_seconds);
  double volume = 0;
  const Eigen::VectorXd w = vertex_weights(s.model, &volume);
  for (const std::string family : {"bending", "axial", "torsion"}) {
    const Eigen::MatrixXd B = bar_fields(s.model.mesh.vertices, spec.length, family);
    std::vector<double> captured;
    for (int i = 0; i < s.model.num_modes(); ++i) captured.push_back(captured_fraction(s.model.shapes[size_t(i)], w, B));
    std::vector<double> ref;
    if (family == "bending") ref = timoshenko_free_free_hz(mat, spec.length, spec.width, spec.thickness, spec.bending_modes);
    for (int n = 1; family == "axial" && n <= spec.axial_modes; ++n) ref.push_back(axial_bar_hz(mat, spec.length, n));
    for (int n = 1; family == "torsion" && n <= spec.torsion_modes; ++n)
      ref.push_back(torsion_bar_hz(mat, spec.length, spec.width, spec.thickness, n));
    match_family(s.model, captured, family, ref, &c.matches);
  }
  return c;
}

SolidCheck check_free_sphere_solid(const SphereSpec& spec) {
  const Material mat = load_material(spec.material);
  MeshSize size;
  size.edge_length = spec.edge;
  TriMesh surface = make_sphere(spec.radius, size);
  ObjectModesOptions check;
  check.solid = true;
  check.units = LengthUnit::m;
  check.source = "sphere";
  prepare_object_mesh(surface, check);
  const Solved s = mesh_and_solve(surface, spec.edge, spec.fe_degree, spec.modes, mat, "sphere");
  SolidCheck c;
  char name[160];
  std::snprintf(name, sizeof name, "%s sphere a = %.3g m, edge %.3g m, P%d", spec.material.c_str(), spec.radius,
                spec.edge, spec.fe_degree);
  c.name = name;
  c.fe_degree = spec.fe_degree;
  c.spacing = spec.edge;
  fill_common(&c, s.model, s.report.tetrahedra, s.report, s.mesh_seconds, s.solve_seconds);
  double volume = 0;
  const Eigen::VectorXd w = vertex_weights(s.model, &volume);
  const Eigen::Vector3d centre = 0.5 * (s.model.mesh.vertices.colwise().minCoeff() + s.model.mesh.vertices.colwise().maxCoeff()).transpose();
  const double cs = std::sqrt(mat.youngs_modulus / (2 * (1 + mat.poisson_ratio)) / mat.density);
  const double fT = sphere_t2_omega_a_over_cs() * cs / (2 * kPi * spec.radius);
  const double fS = sphere_s2_omega_a_over_cs(mat.poisson_ratio) * cs / (2 * kPi * spec.radius);
  for (const bool toroidal : {true, false}) {
    const Eigen::MatrixXd B = sphere_fields(s.model.mesh.vertices, centre, spec.radius, toroidal);
    std::vector<double> captured;
    for (int i = 0; i < s.model.num_modes(); ++i) captured.push_back(captured_fraction(s.model.shapes[size_t(i)], w, B));
    match_family(s.model, captured, toroidal ? "T2" : "S2", std::vector<double>(5, toroidal ? fT : fS), &c.matches);
  }
  return c;
}

std::vector<ConvergenceRow> bar_bending_convergence(const BarSpec& spec, const std::vector<double>& spacings) {
  const Material mat = load_material(spec.material);
  std::vector<ConvergenceRow> rows;
  for (double sp : spacings) {
    const double t0 = wall_seconds();
    const double max_edge = spec.keep_surface_grid ? sp * std::sqrt(2.0) * (1 + 1e-9) : sp;
    const Solved s = mesh_and_solve(make_box_surface(spec.length, spec.width, spec.thickness, sp), max_edge, spec.fe_degree,
                                    spec.modes, mat, "bar", spec.keep_surface_grid ? 1 : spec.elements_through);
    double volume = 0;
    const Eigen::VectorXd w = vertex_weights(s.model, &volume);
    const Eigen::MatrixXd B = bar_fields(s.model.mesh.vertices, spec.length, "bending");
    ConvergenceRow row;
    row.spacing = sp;
    row.tetrahedra = s.report.tetrahedra.tetrahedra.rows();
    row.unknowns = s.report.unknowns;
    for (int i = 0; i < s.model.num_modes(); ++i)
      if (captured_fraction(s.model.shapes[size_t(i)], w, B) >= kIdentifyFraction) {
        row.eigenvalue = s.model.eigenvalues[i];
        row.frequency_hz = s.model.frequency_hz(i);
        break;
      }
    row.seconds = wall_seconds() - t0;
    rows.push_back(row);
  }
  return rows;
}

std::vector<ConvergenceRow> bar_bending_convergence_structured(const BarSpec& spec, const std::vector<int>& cells_through) {
  const Material mat = load_material(spec.material);
  std::vector<ConvergenceRow> rows;
  for (int n : cells_through) {
    const double t0 = wall_seconds();
    const TetMesh tet = make_box_tet_mesh(spec.length, spec.width, spec.thickness, n);
    SolidModesOptions so;
    so.fe_degree = spec.fe_degree;
    so.solve.num_modes = spec.modes;
    so.solve.progress = false;
    so.solve.verify_count = false;  // see mesh_and_solve
    SolidModesReport rep;
    const ModalModel model = compute_solid_modes(tet, mat, so, &rep);
    double volume = 0;
    const Eigen::VectorXd w = vertex_weights(model, &volume);
    const Eigen::MatrixXd B = bar_fields(model.mesh.vertices, spec.length, "bending");
    ConvergenceRow row;
    row.spacing = spec.thickness / n;
    row.tetrahedra = tet.tetrahedra.rows();
    row.unknowns = rep.unknowns;
    for (int i = 0; i < model.num_modes(); ++i)
      if (captured_fraction(model.shapes[size_t(i)], w, B) >= kIdentifyFraction) {
        row.eigenvalue = model.eigenvalues[i];
        row.frequency_hz = model.frequency_hz(i);
        break;
      }
    row.seconds = wall_seconds() - t0;
    rows.push_back(row);
  }
  return rows;
}

double observed_order(double s0, double s1, double s2, double d0, double d1) {
  if (!(s0 > s1 && s1 > s2 && s2 > 0) || !(d0 / d1 > 0)) return NAN;
  auto g = [&](double p) { return (std::pow(s0, p) - std::pow(s1, p)) / (std::pow(s1, p) - std::pow(s2, p)) - d0 / d1; };
  double lo = 0.25, hi = 16;
  if (g(lo) * g(hi) > 0) return NAN;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

// ---------------------------------------------------------------------------------------------
// The report
// ---------------------------------------------------------------------------------------------

namespace {

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string matches_table(const SolidCheck& c) {
  std::string md = "| family | order | mode | captured | reference (Hz) | computed (Hz) | error |\n|---|---|---|---|---|---|---|\n";
  for (const auto& m : c.matches)
    md += "| " + m.family + " | " + std::to_string(m.order) + " | " + (m.mode < 0 ? "-" : std::to_string(m.mode)) +
          " | " + fmt("%.3f", m.captured) + " | " + fmt("%.2f", m.reference_hz) + " | " +
          (m.mode < 0 ? std::string("not found") : fmt("%.2f", m.computed_hz)) + " | " +
          (m.mode < 0 ? std::string("-") : fmt("%+.3f %%", 100 * m.error)) + " |\n";
  md += "\n" + std::to_string(c.tetrahedra) + " tetrahedra, " + std::to_string(c.unknowns) + " unknowns, " +
        std::to_string(c.rigid_modes_removed) + " rigid modes removed, max backward error " + fmt("%.1e", c.max_residual) +
        ", mass error " + fmt("%.1e", c.mass_error) + ", thinnest wall " + fmt("%.4g", c.min_wall_thickness) +
        " m; meshing " + fmt("%.1f", c.mesh_seconds) + " s, assembly + solve " + fmt("%.1f", c.solve_seconds) + " s.\n\n";
  return md;
}

}  // namespace

std::string run_solid_study(const SolidStudyOptions& o) {
  std::string md = "# Solid modal analysis: validation\n\n";
  md += "Modes are identified by shape: the fraction of their vertex-lumped mass norm captured by the family's fields "
        "(bar: Legendre P_0..P_12 along the axis times (0,0,1), (1,0,0) or (0,-z,y); sphere: degree-2 toroidal / "
        "spheroidal polynomial fields), at least " + fmt("%.2f", kIdentifyFraction) + ".\n\n";

  // 1. The free–free bar, L/h = 30, two P2 elements through h.
  BarSpec bar;
  const SolidCheck p2 = check_free_bar(bar);
  md += "## Free-free aluminium bar, L/h = 30 (0.3 x 0.02 x 0.01 m), P2, two elements through h\n\n"
        "Bending across h against Timoshenko (Cowper kappa), axial against n/(2L) sqrt(E/rho), torsion against "
        "Saint-Venant (beta = " + fmt("%.4f", saint_venant_beta(2)) + ").\n\n" + matches_table(p2);

  // 2. Locking. (a) The structured surface grid kept: exactly two cells through h on the surface
  // (the test's mesh); (b) the default mesh of section 1, whose √2-long grid diagonals the thin-wall
  // rule bisects (mean tetrahedron edge about h/2.5). Converged value: P2 at three cells through h.
  BarSpec grid = bar;
  grid.keep_surface_grid = true;
  grid.modes = 4;
  grid.axial_modes = grid.torsion_modes = 0;
  grid.bending_modes = 1;
  BarSpec grid1 = grid, lin = grid;
  grid1.fe_degree = 1;
  lin.keep_surface_grid = false;
  lin.fe_degree = 1;
  const SolidCheck g1 = check_free_bar(grid1), g2 = check_free_bar(grid), d1 = check_free_bar(lin);
  BarSpec fine = grid;
  fine.spacing = bar.thickness / 3;
  const double f_timo = timoshenko_free_free_hz(load_material(bar.material), bar.length, bar.width, bar.thickness, 1)[0];
  md += "## Locking: first bending mode, two elements through the thickness\n\n| mesh | elements | tetrahedra | unknowns | "
        "f1 (Hz) | vs Timoshenko | vs converged P2 |\n|---|---|---|---|---|---|---|\n";
  double f_conv = 0;
  long long conv_unknowns = 0, conv_tets = 0;
  if (!o.quick) {
    const auto conv = bar_bending_convergence(fine, {fine.spacing});
    f_conv = conv[0].frequency_hz;
    conv_unknowns = conv[0].unknowns;
    conv_tets = conv[0].tetrahedra;
  }
  const std::pair<const char*, const SolidCheck*> rows2[] = {
      {"surface grid kept (2 cells through h)", &g1}, {"surface grid kept (2 cells through h)", &g2},
      {"default (grid diagonals bisected)", &d1}, {"default (grid diagonals bisected)", &p2}};
  for (const auto& [label, c] : rows2) {
    const ModeMatch* m = c->find("bending", 1);
    const double f = m && m->mode >= 0 ? m->computed_hz : NAN;
    md += std::string("| ") + label + " | P" + std::to_string(c->fe_degree) + " | " + std::to_string(c->tetrahedra) + " | " +
          std::to_string(c->unknowns) + " | " + fmt("%.2f", f) + " | " + fmt("%+.2f %%", 100 * (f / f_timo - 1)) + " | " +
          (f_conv > 0 ? fmt("%+.3f %%", 100 * (f / f_conv - 1)) : std::string("-")) + " |\n";
  }
  if (f_conv > 0)
    md += "| converged: grid kept, 3 cells through h | P2 | " + std::to_string(conv_tets) + " | " + std::to_string(conv_unknowns) +
          " | " + fmt("%.2f", f_conv) + " | " + fmt("%+.2f %%", 100 * (f_conv / f_timo - 1)) + " | 0 |\n";
  md += "\n";

  // 3. Convergence of the P2 eigenvalue, L/h = 10 bar: structured Kuhn meshes (a uniform family),
  // then gmsh-filled meshes of structured surface grids (the interior is not refined uniformly).
  BarSpec shortbar = bar;
  shortbar.length = 0.1;
  shortbar.modes = 2;
  shortbar.keep_surface_grid = true;
  auto table = [&](const std::vector<ConvergenceRow>& rows) {
    std::string t = "| spacing (m) | tetrahedra | unknowns | f1 (Hz) | lambda_k - lambda_{k+1} | observed p | time (s) |\n"
                    "|---|---|---|---|---|---|---|\n";
    for (size_t k = 0; k < rows.size(); ++k) {
      std::string d = "-", p = "-";
      if (k + 1 < rows.size()) d = fmt("%.4e", rows[k].eigenvalue - rows[k + 1].eigenvalue);
      if (k + 2 < rows.size()) {
        const double d0 = rows[k].eigenvalue - rows[k + 1].eigenvalue, d1 = rows[k + 1].eigenvalue - rows[k + 2].eigenvalue;
        p = fmt("%.2f", observed_order(rows[k].spacing, rows[k + 1].spacing, rows[k + 2].spacing, d0, d1));
      }
      t += "| " + fmt("%.4g", rows[k].spacing) + " | " + std::to_string(rows[k].tetrahedra) + " | " +
           std::to_string(rows[k].unknowns) + " | " + fmt("%.3f", rows[k].frequency_hz) + " | " + d + " | " + p + " | " +
           fmt("%.1f", rows[k].seconds) + " |\n";
    }
    return t + "\n";
  };
  std::vector<int> cells = {2, 3, 4};  // (n = 1: the first bending mode is not among the first two)
  if (!o.quick) cells.push_back(6);
  md += "## Convergence of the quadratic elements (first bending eigenvalue, bar 0.1 x 0.02 x 0.01 m)\n\n"
        "Observed order p from successive differences d_k = lambda_k - lambda_{k+1} (no reference needed): the p with "
        "(s_k^p - s_{k+1}^p) / (s_{k+1}^p - s_{k+2}^p) = d_k / d_{k+1}; O(h^4) means p = 4.\n\n"
        "Structured meshes (cubes of edge s = h/n, 6 Kuhn tetrahedra each; n = " + std::to_string(cells.front()) + ".." +
        std::to_string(cells.back()) + " cells through h):\n\n" + table(bar_bending_convergence_structured(shortbar, cells)) +
        "gmsh meshes of structured surface grids of spacing s = h/n (the interior Delaunay fill is not a uniform "
        "refinement, so the observed order scatters):\n\n" +
        table(bar_bending_convergence(shortbar, o.quick ? std::vector<double>{0.01, 0.005, 0.01 / 3}
                                                         : std::vector<double>{0.01, 0.005, 0.01 / 3, 0.0025, 0.002}));

  // 4. The free solid sphere.
  SphereSpec sphere;
  const SolidCheck sp = check_free_sphere_solid(sphere);
  md += "## Free solid steel sphere, a = 0.1 m (Lamb: T2 omega a / c_S = " + fmt("%.4f", sphere_t2_omega_a_over_cs()) +
        ", S2 " + fmt("%.4f", sphere_s2_omega_a_over_cs(load_material("steel").poisson_ratio)) + ")\n\n" + matches_table(sp);
  return md;
}

// ---------------------------------------------------------------------------------------------
// Cost of linear against quadratic tetrahedra (`validate solids-cost`)
// ---------------------------------------------------------------------------------------------

namespace {

struct CostRow {
  int degree = 0, cells = 0;
  long long unknowns = 0, tetrahedra = 0, factor_nonzeros = 0;
  double frequency_hz = 0, eigenvalue = 0, seconds = 0, peak_rss_mb = 0;
};

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024;  // Linux: kilobytes
}

CostRow cost_run(const BarSpec& spec, const Material& mat, int degree, int n) {
  const TetMesh tet = make_box_tet_mesh(spec.length, spec.width, spec.thickness, n);
  SolidModesOptions so;
  so.fe_degree = degree;
  so.solve.num_modes = spec.modes;
  so.solve.progress = false;
  so.solve.verify_count = false;  // see mesh_and_solve; the mode is identified by shape
  SolidModesReport rep;
  const double t0 = wall_seconds();
  const ModalModel model = compute_solid_modes(tet, mat, so, &rep);
  CostRow row;
  row.seconds = wall_seconds() - t0;  // assembly + factorization + Lanczos, not meshing or identification
  row.degree = degree;
  row.cells = n;
  row.unknowns = rep.unknowns;
  row.tetrahedra = tet.tetrahedra.rows();
  row.factor_nonzeros = rep.solve.factor_nonzeros;
  row.peak_rss_mb = peak_rss_mb();
  double volume = 0;
  const Eigen::VectorXd w = vertex_weights(model, &volume);
  const Eigen::MatrixXd B = bar_fields(model.mesh.vertices, spec.length, "bending");
  for (int i = 0; i < model.num_modes(); ++i)
    if (captured_fraction(model.shapes[size_t(i)], w, B) >= kIdentifyFraction) {
      row.eigenvalue = model.eigenvalues[i];
      row.frequency_hz = model.frequency_hz(i);
      break;
    }
  spdlog::info("solids-cost: P{} n = {}, {} unknowns, f1 = {:.4f} Hz, {:.2f} s", degree, n, row.unknowns, row.frequency_hz,
               row.seconds);
  return row;
}

// Least-squares line through (log x, log y): y = exp(c) x^slope.
struct PowerFit {
  double slope = NAN, c = NAN;
  double at(double x) const { return std::exp(c + slope * std::log(x)); }
};
PowerFit power_fit(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  PowerFit f;
  if (n < 2) return f;
  f.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  f.c = (sy - f.slope * sx) / n;
  return f;
}

// P1 unknowns of make_box_tet_mesh with n cells through h: 3 per grid vertex.
double p1_unknowns(const BarSpec& s, double n) {
  return 3 * (s.length / s.thickness * n + 1) * (s.width / s.thickness * n + 1) * (n + 1);
}

}  // namespace

std::string run_solid_cost_study(double time_limit_s) {
  BarSpec spec;  // 0.3 x 0.02 x 0.01 m aluminium, L/h = 30
  spec.modes = 4;  // the first weak-axis bending mode is the lowest elastic one at L/h = 30
  const Material mat = load_material(spec.material);
  // The limits of P1 refinement: the brief's 20 GB, estimated (never allocated) from the factor's
  // nonzeros (8 bytes each) extrapolated in the unknowns, and from the peak RSS (the factor
  // estimate times the finest run's RSS-to-factor ratio: the machine has 24 GB); and an optional
  // wall-time cap so that a quick study runs in minutes, beyond which P1's cost is extrapolated.
  const double memory_limit_bytes = 20e9;

  // P2 on n = 1..4 cells through h (n = 4: about 1.1e5 unknowns).
  std::vector<CostRow> p2;
  for (int n : {1, 2, 3, 4}) p2.push_back(cost_run(spec, mat, 2, n));
  // Reference: Richardson extrapolation of λ = λ∞ + C s^p from the three finest P2 meshes (p
  // observed, not assumed); the finest P2 value when no order is found.
  const size_t k = p2.size() - 3;
  const double s0 = spec.thickness / p2[k].cells, s1 = spec.thickness / p2[k + 1].cells, s2 = spec.thickness / p2[k + 2].cells;
  const double d0 = p2[k].eigenvalue - p2[k + 1].eigenvalue, d1 = p2[k + 1].eigenvalue - p2[k + 2].eigenvalue;
  const double p = observed_order(s0, s1, s2, d0, d1);
  double lambda_ref = p2.back().eigenvalue;
  if (std::isfinite(p)) lambda_ref = p2.back().eigenvalue - d1 * std::pow(s2, p) / (std::pow(s1, p) - std::pow(s2, p));
  const double f_ref = std::sqrt(lambda_ref) / (2 * kPi);
  auto error = [&](const CostRow& r) { return std::abs(r.frequency_hz / f_ref - 1); };
  const CostRow& target_row = p2[1];  // the coarsest-but-one P2 mesh
  const double target = error(target_row);

  // P1, refined until it reaches the target or a limit.
  std::vector<CostRow> p1;
  std::string stop = "";
  for (int n : {1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 18, 20, 22, 24, 32}) {
    if (p1.size() >= 2) {  // estimate this mesh's cost from the finest (up to three) measured ones
      std::vector<double> N, nnz, T;
      for (size_t i = p1.size() >= 3 ? p1.size() - 3 : 0; i < p1.size(); ++i)
        N.push_back(double(p1[i].unknowns)), nnz.push_back(double(p1[i].factor_nonzeros)), T.push_back(p1[i].seconds);
      const double Nn = p1_unknowns(spec, n);
      const double factor_bytes = 8 * power_fit(N, nnz).at(Nn);
      const double rss_per_factor = p1.back().peak_rss_mb * 1e6 / (8.0 * double(p1.back().factor_nonzeros));
      if (factor_bytes > memory_limit_bytes) {
        stop = "stopped before n = " + std::to_string(n) + ": estimated factor memory above 20 GB";
        break;
      }
      if (factor_bytes * rss_per_factor > memory_limit_bytes) {
        stop = "stopped before n = " + std::to_string(n) + ": estimated peak memory " +
               fmt("%.1f", factor_bytes * rss_per_factor / 1e9) + " GB, above 20 GB (factor " +
               fmt("%.1f", factor_bytes / 1e9) + " GB times the last run's RSS-to-factor ratio " +
               fmt("%.2f", rss_per_factor) + ")";
        break;
      }
      if (time_limit_s > 0 && power_fit(N, T).at(Nn) > time_limit_s) {
        stop = "stopped before n = " + std::to_string(n) + ": estimated time above " + fmt("%.0f", time_limit_s) +
               " s (the study's run-time cap; the 20 GB limit was not reached)";
        break;
      }
    }
    p1.push_back(cost_run(spec, mat, 1, n));
    if (p1.back().frequency_hz > 0 && error(p1.back()) <= target) {
      stop = "reached the target at n = " + std::to_string(n);
      break;
    }
  }
  if (stop.empty()) stop = "stopped at the end of the mesh list";

  std::string md = "# Solid modal analysis: error against cost, linear and quadratic tetrahedra\n\n";
  md += "Free-free aluminium bar 0.3 x 0.02 x 0.01 m (L/h = 30), first weak-axis bending frequency (identified by "
        "shape); structured meshes make_box_tet_mesh (cubes of edge h/n cut into 6 Kuhn tetrahedra). Reference f1 = " +
        fmt("%.4f", f_ref) + " Hz: " +
        (std::isfinite(p) ? "Richardson extrapolation of the P2 eigenvalues on n = " + std::to_string(p2[k].cells) + ", " +
                                std::to_string(p2[k + 1].cells) + ", " + std::to_string(p2[k + 2].cells) +
                                " (observed order p = " + fmt("%.2f", p) + ")"
                          : std::string("the finest P2 value (no observed order)")) +
        ". Time: wall time of compute_solid_modes (assembly, CHOLMOD factorization, Lanczos; " +
        std::to_string(spec.modes) + " modes, no inertia count). Factor memory: CHOLMOD's factor nonzeros x 8 bytes. "
        "Peak RSS: the process's high-water mark after the run (it includes earlier, larger runs).\n\n";
  md += "| degree | cells through h | unknowns | tets | f1 (Hz) | error of f1 | time (s) | factor memory (MB) | peak RSS (MB) |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto* rows : {&p2, &p1})
    for (const auto& r : *rows)
      md += "| P" + std::to_string(r.degree) + " | " + std::to_string(r.cells) + " | " + std::to_string(r.unknowns) + " | " +
            std::to_string(r.tetrahedra) + " | " + (r.frequency_hz > 0 ? fmt("%.4f", r.frequency_hz) + " | " + fmt("%.2e", error(r))
                                : std::string("not among the first modes (identified by shape) | -")) + " | " +
            fmt("%.2f", r.seconds) + " | " + fmt("%.1f", 8e-6 * double(r.factor_nonzeros)) + " | " +
            fmt("%.0f", r.peak_rss_mb) + " |\n";
  md += "\nTarget: the error of P2 on n = " + std::to_string(target_row.cells) + " (" + fmt("%.2e", target) + "). P1: " + stop + ".\n\n";

  const CostRow& last = p1.back();
  if (error(last) <= target) {
    md += "P1 needs " + std::to_string(last.unknowns) + " unknowns / " + fmt("%.2f", last.seconds) +
          " s (measured) to reach the error P2 reaches with " + std::to_string(target_row.unknowns) + " unknowns / " +
          fmt("%.2f", target_row.seconds) + " s.\n";
    return md;
  }
  // Extrapolation from the finest (up to three) P1 meshes: error ∝ h^a, time ∝ N^b, factor
  // nonzeros ∝ N^c, N from the mesh formula at the needed h.
  std::vector<double> h, e, N, T, nnz;
  for (size_t i = p1.size() >= 3 ? p1.size() - 3 : 0; i < p1.size(); ++i) {
    h.push_back(spec.thickness / p1[i].cells), e.push_back(error(p1[i]));
    N.push_back(double(p1[i].unknowns)), T.push_back(p1[i].seconds), nnz.push_back(double(p1[i].factor_nonzeros));
  }
  const PowerFit fe = power_fit(h, e), ft = power_fit(N, T), fm = power_fit(N, nnz);
  const double h_needed = std::exp((std::log(target) - fe.c) / fe.slope);
  const double n_needed = spec.thickness / h_needed, N_needed = p1_unknowns(spec, n_needed);
  md += "Fits on the " + std::to_string(h.size()) + " finest P1 meshes: error ~ h^" + fmt("%.2f", fe.slope) + ", time ~ N^" +
        fmt("%.2f", ft.slope) + ", factor nonzeros ~ N^" + fmt("%.2f", fm.slope) + ". Needed: h = h/" +
        fmt("%.1f", n_needed) + ", factor memory about " + fmt("%.3g", 8e-9 * fm.at(N_needed)) +
        " GB. These are power laws of the measured range carried over about three decades of N: for nested "
        "dissection on 3-D meshes the factor's nonzeros grow as N^(4/3) and its flops as N^2 asymptotically, so the "
        "measured exponents are pre-asymptotic, the extrapolated memory likely high and the time likely low; orders "
        "of magnitude, not predictions.\n\n";
  // Where the 20 GB of factor memory would be reached, and P1's error there (the same fits).
  const double N_20 = std::exp((std::log(memory_limit_bytes / 8) - fm.c) / fm.slope);
  double lo = 1, hi = 1e4;  // n with p1_unknowns(n) = N_20, by bisection (monotone in n)
  for (int it = 0; it < 200; ++it) ((p1_unknowns(spec, 0.5 * (lo + hi)) < N_20) ? lo : hi) = 0.5 * (lo + hi);
  const double n_20 = 0.5 * (lo + hi);
  md += "At 20 GB of factor memory (estimated): " + fmt("%.3g", N_20) + " unknowns, h/" + fmt("%.1f", n_20) +
        ", P1 error about " + fmt("%.2e", fe.at(spec.thickness / n_20)) + ", time about " + fmt("%.3g", ft.at(N_20)) + " s.\n\n";
  md += "P1 needs " + fmt("%.3g", N_needed) + " unknowns / " + fmt("%.3g", ft.at(N_needed)) +
        " s (extrapolated) to reach the error P2 reaches with " + std::to_string(target_row.unknowns) + " unknowns / " +
        fmt("%.2f", target_row.seconds) + " s.\n";
  return md;
}

}  // namespace shellsound
