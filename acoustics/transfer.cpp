#include "acoustics/transfer.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "acoustics/acoustic_domain_mesh.h"
#include "acoustics/ffat_fit.h"
#include "acoustics/open_shell_surrogate.h"
#include "acoustics/source_hash.h"
#include "acoustics/spherical_functions.h"
#include "acoustics/surface_field.h"
#include "meshes/gmsh_surface.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/h5.h"
#include "common/log.h"
#include "common/mpi_session.h"

namespace shellsound::acoustics {

namespace fs = std::filesystem;
using cplx = std::complex<double>;

TransferPreset transfer_preset(const std::string& name) {
  TransferPreset p;
  p.name = name;
  if (name == "draft") {
    p.fe_degree = 2;
    p.points_per_wavelength = 8;
    p.max_layer_ratio = 0.35;
    p.angular_points_per_order = 8;
    p.min_cells_per_cube_edge = 3;
    p.sample_radii = 4;
    p.max_terms = 3;
    p.fit_tolerance = 1e-2;
    p.pml_layers = 6;
    p.angular_tolerance = 0.02;
    p.expansion_floor = 1e-2;
    p.free_edge_ratio = 0.25;
  } else if (name == "standard") {
    // the defaults of TransferPreset
  } else if (name == "reference") {
    p.fe_degree = 3;
    p.points_per_wavelength = 20;
    p.max_layer_ratio = 0.15;
    p.angular_points_per_order = 16;
    p.min_cells_per_cube_edge = 6;
    p.sample_radii = 7;
    p.max_terms = 6;
    p.fit_tolerance = 1e-4;
    p.pml_layers = 10;
    p.angular_tolerance = 5e-4;  // the maps err as their bilinear grid does: 2e-3 gave 1.2–1.8e-3 for n = 1–3
    p.max_grid_refinements = 5;
    p.expansion_floor = 1e-4;
    p.free_edge_ratio = 0.0625;
    p.generic_pml_max_wavelengths = 0;  // the 0.5a PML at every ka
  } else if (name == "standard-direct") {
    p.sampling = "fem";
    p.sample_outer = 2.5;
  } else if (name == "naive") {
    // What a plain FEM + PML run does (benchmarks/transfer_vs_naive.sh): the same sample shells
    // as standard (1.25a..6a), each sampled from the FEM solution, so the domain reaches
    // 6a·(1 + gap) + PML; uniform layers, no grading. Refined by points_per_wavelength.
    p.sampling = "fem";
    p.uniform_layers = true;
  } else {
    throw InputError("unknown transfer preset '" + name + "'",
                     "use --preset draft, standard, reference, standard-direct or naive");
  }
  return p;
}

MeshPath parse_mesh_path(const std::string& name) {
  if (name == "auto") return MeshPath::automatic;
  if (name == "generic") return MeshPath::generic;
  if (name == "shells") return MeshPath::shells;
  throw InputError("unknown mesh path '" + name + "'", "use --mesh-path auto, generic or shells");
}

const char* to_string(MeshPath path) {
  switch (path) {
    case MeshPath::automatic: return "auto";
    case MeshPath::generic: return "generic";
    case MeshPath::shells: return "shells";
  }
  return "?";
}

double modal_surface_wavelength(const TriMesh& mesh, const RowMatrixX3d& shape) {
  RowMatrixX3d vertex_normal = RowMatrixX3d::Zero(mesh.num_vertices(), 3);
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)), b = mesh.vertices.row(mesh.triangles(t, 1)),
                          d = mesh.vertices.row(mesh.triangles(t, 2));
    const Eigen::RowVector3d n = (b - a).cross(d - a).transpose();  // |n| = 2 × area
    for (int c = 0; c < 3; ++c) vertex_normal.row(mesh.triangles(t, c)) += n;
  }
  Eigen::VectorXd w(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double len = vertex_normal.row(v).norm();
    w[v] = len > 0 ? shape.row(v).dot(vertex_normal.row(v)) / len : 0.0;
  }
  double gradient = 0, value = 0;
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const int i = mesh.triangles(t, 0), j = mesh.triangles(t, 1), k = mesh.triangles(t, 2);
    const Eigen::Vector3d a = mesh.vertices.row(i), b = mesh.vertices.row(j), d = mesh.vertices.row(k);
    const Eigen::Vector3d n = (b - a).cross(d - a);
    const double area = 0.5 * n.norm();
    if (!(area > 0)) continue;
    // ∇w of the P1 interpolant: Σ w_v (n̂ × e_v)/(2A), e_v the edge opposite v.
    const Eigen::Vector3d nh = n.normalized();
    const Eigen::Vector3d g = (w[i] * nh.cross(d - b) + w[j] * nh.cross(a - d) + w[k] * nh.cross(b - a)) / (2 * area);
    gradient += area * g.squaredNorm();
    // ∫ w² over the triangle (P1): A/6 (w_i² + w_j² + w_k² + w_i w_j + w_j w_k + w_k w_i).
    value += area / 6 * (w[i] * w[i] + w[j] * w[j] + w[k] * w[k] + w[i] * w[j] + w[j] * w[k] + w[k] * w[i]);
  }
  if (!(value > 0)) return 0.0;
  if (!(gradient > 0)) return HUGE_VAL;
  return 2 * M_PI / std::sqrt(gradient / value);
}

Radiator make_radiator(const TriMesh& surface) {
  Radiator r;
  r.surface = surface;
  // Only the vertices the triangles use: a solid's file also holds its interior FE vertices.
  std::vector<char> used(size_t(surface.num_vertices()), 0);
  for (int t = 0; t < surface.num_triangles(); ++t)
    for (int c = 0; c < 3; ++c) used[size_t(surface.triangles(t, c))] = 1;
  const BoundingSphere sphere = bounding_sphere(surface);
  r.center = sphere.center;
  r.bounding_radius = sphere.radius;
  const int count = int(std::count(used.begin(), used.end(), char(1)));
  double mean = 0;
  for (int v = 0; v < surface.num_vertices(); ++v)
    if (used[size_t(v)]) mean += (surface.vertices.row(v).transpose() - r.center).norm() / count;
  double spread = 0;
  for (int v = 0; v < surface.num_vertices(); ++v)
    if (used[size_t(v)]) spread = std::max(spread, std::abs((surface.vertices.row(v).transpose() - r.center).norm() - mean));
  r.open_screen = build_edge_topology(surface).num_boundary_edges > 0;
  if (spread <= 5e-3 * mean && !r.open_screen) r.sphere_radius = mean;
  return r;
}

namespace {

// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n).
void gauss_legendre(int n, std::vector<double>* x, std::vector<double>* w) {
  x->resize(size_t(n));
  w->resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int j = 2; j <= n; ++j) {
        const double p2 = ((2 * j - 1) * z * p1 - (j - 1) * p0) / j;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    (*x)[size_t(i)] = z;
    (*w)[size_t(i)] = 2 / ((1 - z * z) * dp * dp);
  }
}

// Gauss–Legendre in cos θ (nq nodes) times the trapezoid rule in φ (2 n_max + 2 nodes): exact for
// products of harmonics of degree ≤ n_max when nq ≥ n_max + 1.
struct SphereQuadrature {
  int n_max, nq, nphi;
  std::vector<double> x, w;
  SphereQuadrature(int n_max_, int nq_) : n_max(n_max_), nq(nq_), nphi(2 * n_max_ + 2) { gauss_legendre(nq, &x, &w); }
  double theta(int i) const { return std::acos(x[size_t(i)]); }
  double phi(int j) const { return 2 * M_PI * j / nphi; }
  // Unit directions of the nodes, θ-major.
  std::vector<Eigen::Vector3d> directions() const {
    std::vector<Eigen::Vector3d> d;
    for (int i = 0; i < nq; ++i)
      for (int j = 0; j < nphi; ++j)
        d.emplace_back(std::sin(theta(i)) * std::cos(phi(j)), std::sin(theta(i)) * std::sin(phi(j)), std::cos(theta(i)));
    return d;
  }
  // c_nm = ∮ f Y_nm dΩ from f at directions(), (n, m) in real_spherical_harmonics_upto's order.
  std::vector<cplx> project(const std::vector<cplx>& f) const {
    const int Q = (n_max + 1) * (n_max + 1);
    std::vector<cplx> c(size_t(Q), 0.0);
    for (int i = 0; i < nq; ++i)
      for (int j = 0; j < nphi; ++j) {
        const cplx weighted = w[size_t(i)] * (2 * M_PI / nphi) * f[size_t(i * nphi + j)];
        const std::vector<double> y = real_spherical_harmonics_upto(n_max, theta(i), phi(j));
        for (int q = 0; q < Q; ++q) c[size_t(q)] += weighted * y[size_t(q)];
      }
    return c;
  }
};

// Degree N of the spherical-harmonic expansion of g on the sphere of radius a holding all but
// 1e-4 of its energy (1 % in amplitude): Gauss–Legendre in cos θ, trapezoid in φ, exact for degrees ≤ n_max.
int estimate_angular_degree(const NeumannData& g, const Eigen::Vector3d& center, double a) {
  const int n_max = 24;
  const SphereQuadrature quadrature(n_max, n_max + 2);
  std::vector<cplx> values;
  for (const Eigen::Vector3d& n : quadrature.directions()) values.push_back(g(center + a * n, n));
  const std::vector<cplx> c = quadrature.project(values);
  std::vector<double> energy(size_t(n_max + 1), 0.0);
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q) energy[size_t(n)] += std::norm(c[size_t(q)]);
  double total = 0;
  for (double e : energy) total += e;
  double cumulative = 0;
  for (int n = 0; n <= n_max; ++n) {
    cumulative += energy[n];
    if (cumulative >= (1 - 1e-4) * total) return n;
  }
  return n_max;
}

// Radii of the hex layer interfaces from a to R_pml and on through the PML: thickness
// min(p λ / ppw, ratio · r) in the air. In the PML the layers grow geometrically (×1.5) away
// from R_pml: at low ka a thin PML stretches r̃ = r + (i/k)∫τ steeply right at R_pml
// (|dr̃/dr| ~ 1/(k L)), and uniform layers reflect there (measured: 16 % error at ka = 0.1 with 4
// uniform layers, 0.08 % with 16).
// With `uniform` (the naive baseline, preset naive): ceil((R_pml − a)/h_wave) equal layers in the air and
// max(pml_layers, ceil(L/h_wave)) equal layers in the PML.
std::vector<double> shell_layer_radii(double a, double r_pml, double r_ext, double h_wave, double ratio,
                                      int pml_layers, bool uniform = false) {
  std::vector<double> radii{a};
  if (uniform) {
    const int n_air = std::max(1, int(std::ceil((r_pml - a) / h_wave - 1e-9)));
    for (int i = 1; i <= n_air; ++i) radii.push_back(i == n_air ? r_pml : a + (r_pml - a) * i / n_air);
    const int n_pml = std::max({pml_layers, 2, int(std::ceil((r_ext - r_pml) / h_wave - 1e-9))});
    for (int i = 1; i <= n_pml; ++i) radii.push_back(i == n_pml ? r_ext : r_pml + (r_ext - r_pml) * i / n_pml);
    return radii;
  }
  double r = a;
  while (r < r_pml) {
    const double h = std::min(h_wave, ratio * r);
    const int remaining = int(std::ceil((r_pml - r) / h - 1e-9));
    r = remaining <= 1 ? r_pml : r + (r_pml - r) / remaining;
    radii.push_back(r);
  }
  const double q = 1.5, L = r_ext - r_pml;
  const int n = std::max(pml_layers, 2);
  double t = L * (q - 1) / (std::pow(q, n) - 1);
  for (int i = 1; i <= n; ++i, t *= q) radii.push_back(i == n ? r_ext : radii.back() + t);
  return radii;
}

std::vector<double> geometric_radii(double r0, double r1, int n) {
  std::vector<double> r(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) r[size_t(i)] = n == 1 ? r0 : r0 * std::pow(r1 / r0, double(i) / (n - 1));
  return r;
}

// Samples p(R_i, direction d) [nR, D] at center + R_i d.
Eigen::MatrixXcd sample_pressure(const HelmholtzPmlSolver& solver, int index, const Eigen::Vector3d& center,
                                 const std::vector<double>& radii, const std::vector<Eigen::Vector3d>& directions) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(radii.size() * directions.size());
  for (double r : radii)
    for (const auto& d : directions) points.push_back(center + r * d);
  const std::vector<cplx> p = solver.pressure(index, points);
  Eigen::MatrixXcd samples(Eigen::Index(radii.size()), Eigen::Index(directions.size()));
  for (size_t i = 0; i < radii.size(); ++i)
    for (size_t d = 0; d < directions.size(); ++d) samples(Eigen::Index(i), Eigen::Index(d)) = p[i * directions.size() + d];
  return samples;
}


}  // namespace

// The FEM solution on the sphere R_s expanded in outgoing waves (docs/theory.md §1.4, §2.2):
//   c_nm = ∮ p(R_s, ·) Y_nm dΩ / h_n(k R_s),   p(R, θ, φ) = Σ_nm c_nm h_n(kR) Y_nm(θ, φ),
// exact for R ≥ R_s when every source lies inside R_s. The quadrature (Gauss–Legendre in cos θ
// times the trapezoid rule in φ) integrates the products exactly up to degree n_max.
OutgoingExpansion::OutgoingExpansion(const HelmholtzPmlSolver& solver, int index, const Eigen::Vector3d& center,
                                     double radius, double k, int n_max, double noise_floor, int resolved_degree)
    : center_(center), radius_(radius), k_(k), n_max_(n_max) {
  const SphereQuadrature quadrature(n_max, n_max + 1);
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& d : quadrature.directions()) points.push_back(center + radius * d);
  const std::vector<cplx> c = quadrature.project(solver.pressure(index, points));
  coefficients_ = Eigen::Map<const Eigen::VectorXcd>(c.data(), Eigen::Index(c.size()));
  const std::vector<cplx> h = spherical_hankel1_upto(n_max, k * radius);
  // Energy per degree at R_s, before dividing by h_n.
  std::vector<double> degree_energy(size_t(n_max + 1), 0.0);
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q) {
      degree_energy[size_t(n)] += std::norm(coefficients_[q]);
      coefficients_[q] /= h[size_t(n)];
    }
  double total = 0;
  for (double e : degree_energy) total += e;
  if (spdlog::should_log(spdlog::level::debug)) {
    std::string spectrum;
    for (int n = 0; n <= n_max; ++n)
      spectrum += fmt::format(" {}:{:.1e}", n, total > 0 ? std::sqrt(degree_energy[size_t(n)] / total) : 0.0);
    spdlog::debug("outgoing expansion at R = {:.4g} m, kR = {:.3g}, share per degree:{}", radius, k * radius, spectrum);
  }
  // Coefficients whose wave at R_s is below the noise floor (relative to the largest), or of a
  // degree finer than the mesh resolves, are the FEM's discretization error, not radiation:
  // dropped, so that the FFAT fit does not turn them into spurious higher terms. The second kind
  // can be above the floor: on the shells path's cube sphere (40 Q2 nodes around a great circle)
  // the order-3 sphere at ka = π had 2.5e-3 of its field at R_s in degrees 17–21, at two nodes
  // per wavelength; decaying like (R_s/R)^{n+1} they are gone by 1.5a, but close in the fit's
  // fifth term held them, at 1.4e-2 of |p| (test TransferShells.OrderThreeExtraTermStandard).
  double largest = 0;
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q) largest = std::max(largest, std::abs(coefficients_[q] * h[size_t(n)]));
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q)
      if (n > resolved_degree || std::abs(coefficients_[q] * h[size_t(n)]) < noise_floor * largest) coefficients_[q] = 0;
  if (resolved_degree < n_max && spdlog::should_log(spdlog::level::debug)) {
    double above = 0;
    for (int n = resolved_degree + 1; n <= n_max; ++n) above += degree_energy[size_t(n)];
    spdlog::debug("outgoing expansion: degrees {}-{}, finer than the mesh resolves, dropped ({:.1e} of the field at R_s)",
                  resolved_degree + 1, n_max, total > 0 ? std::sqrt(above / total) : 0.0);
  }
  tail_ = total > 0 ? std::sqrt((degree_energy[size_t(n_max)] + (n_max > 0 ? degree_energy[size_t(n_max - 1)] : 0)) / total)
                    : 0;
}

int OutgoingExpansion::highest_degree() const {
  for (int n = n_max_; n >= 0; --n)
    for (int q = n * n; q < (n + 1) * (n + 1); ++q)
      if (coefficients_[q] != cplx(0)) return n;
  return -1;
}

// Y_nm are orthonormal: ∮|p|² dΩ at R is Σ |c_nm h_n(kR)|².
double OutgoingExpansion::share_from_degree(int n_from, double radius) const {
  const std::vector<cplx> h = spherical_hankel1_upto(n_max_, k_ * radius);
  double above = 0, total = 0;
  for (int n = 0, q = 0; n <= n_max_; ++n)
    for (int m = -n; m <= n; ++m, ++q) {
      const double e = std::norm(coefficients_[q] * h[size_t(n)]);
      total += e;
      if (n >= n_from) above += e;
    }
  return total > 0 ? std::sqrt(above / total) : 0;
}

// Far field p → Σ c_nm (−i)^{n+1} e^{ikR}/(kR) Y_nm, so W = ∮ |p|²/(2ρc) R² dΩ = Σ |c_nm|² / (2ρck²).
double OutgoingExpansion::radiated_power(double air_density, double sound_speed) const {
  return coefficients_.squaredNorm() / (2 * air_density * sound_speed * k_ * k_);
}

// B(q, i) = c_q h_n(q)(k R_i): the expansion's coefficients at each radius, [Q, nR].
Eigen::MatrixXcd OutgoingExpansion::radial_coefficients(const std::vector<double>& radii) const {
  Eigen::MatrixXcd B(coefficients_.size(), Eigen::Index(radii.size()));
  for (size_t i = 0; i < radii.size(); ++i) {
    const std::vector<cplx> h = spherical_hankel1_upto(n_max_, k_ * radii[i]);
    for (int n = 0, q = 0; n <= n_max_; ++n)
      for (int m = -n; m <= n; ++m, ++q) B(q, Eigen::Index(i)) = coefficients_[q] * h[size_t(n)];
  }
  return B;
}

Eigen::MatrixXcd OutgoingExpansion::pressure(const std::vector<double>& radii,
                                             const std::vector<Eigen::Vector3d>& directions) const {
  std::vector<double> theta, phi;
  for (const Eigen::Vector3d& d : directions) {
    const auto [t, f] = direction_angles(d);
    theta.push_back(t);
    phi.push_back(f);
  }
  return harmonic_sum_at(radial_coefficients(radii), n_max_, theta, phi);
}

Eigen::MatrixXcd OutgoingExpansion::pressure_on_grid(const std::vector<double>& radii, const std::vector<double>& theta,
                                                     const std::vector<double>& phi) const {
  return harmonic_sum_on_grid(radial_coefficients(radii), n_max_, theta, phi);
}

namespace {

// The most FFAT terms a map may hold (multipole sampling: the expansion's highest degree + 1).
constexpr int kMaxFfatTerms = 16;
// The outgoing expansion's highest degree (its projection samples (n+1)(2n+2) points).
constexpr int kMaxExpansionDegree = 48;
// Nodes per wavelength below which a wave on the air mesh is its discretization error (twice
// the two of the Nyquist limit, where the mesh's error waves peak).
constexpr int kResolvedNodesPerWavelength = 4;

// M by leave-one-radius-out prediction: for each M, fit without radius i and predict it; the
// largest relative misfit over i measures what M costs in extrapolation, not only in residual.
// The smallest M within 1.2× of the best such error wins.
FfatFit choose_terms_and_fit(double k, const std::vector<double>& radii, const Eigen::MatrixXcd& samples,
                             const TransferPreset& preset, int max_terms, int* terms_out,
                             double* loo_out = nullptr) {
  const int nr = int(radii.size());
  const int m_max = std::min(max_terms, nr - 2);
  const std::vector<double> loo =
      m_max >= 1 ? ffat_leave_one_out_misfits(k, radii, samples, m_max) : std::vector<double>{0.0};
  const double best = *std::min_element(loo.begin(), loo.end());
  int m = 1;
  while (m < m_max && loo[size_t(m - 1)] > std::max(1.2 * best, 0.1 * preset.fit_tolerance)) ++m;
  *terms_out = std::max(m, 1);
  if (loo_out) *loo_out = loo[size_t(*terms_out - 1)];
  return fit_ffat(k, radii, samples, *terms_out);
}

}  // namespace

std::vector<ModeTransfer> transfer_band(const Radiator& radiator, const TransferBand& band,
                                        const TransferOptions& options, int angular_degree,
                                        const std::function<void(size_t, const ModeTransfer&)>& on_done) {
  const double t_start = wall_seconds();
  const TransferPreset& P = options.preset;
  const double c = options.medium.sound_speed;
  const size_t count = band.data.size();
  if (band.omegas.size() != count || (!band.solve.empty() && band.solve.size() != count))
    throw std::invalid_argument("transfer_band: omegas, data and solve differ in length");
  for (const double omega : band.omegas)
    if (!(omega > 0) || !std::isfinite(omega))
      throw InputError("a mode at " + std::to_string(omega / (2 * M_PI)) + " Hz cannot radiate",
                       "remove rigid or zero-frequency modes from the modal model");
  auto to_solve = [&](size_t i) { return band.solve.empty() || band.solve[i]; };
  // The mesh is sized for the band's highest frequency (its shortest wavelength); the PML's
  // floor in wavelengths is taken at the lowest (its longest).
  const double omega_max = *std::max_element(band.omegas.begin(), band.omegas.end());
  const double omega_min = *std::min_element(band.omegas.begin(), band.omegas.end());
  const double k_top = omega_max / c, lambda = 2 * M_PI / k_top, lambda_longest = 2 * M_PI * c / omega_min;
  const double a = radiator.bounding_radius;
  const bool multipole = P.sampling == "multipole";
  const std::vector<NeumannData>& data = band.data;

  MeshPath path = options.mesh_path;
  if (path == MeshPath::automatic) path = radiator.sphere_radius > 0 ? MeshPath::shells : MeshPath::generic;
  if (path == MeshPath::shells && radiator.sphere_radius <= 0)
    throw InputError("--mesh-path shells needs a sphere-like object (all vertices within 0.5 % of one radius)",
                     "use --mesh-path generic (or auto) for this object");
  if (P.uniform_layers && path != MeshPath::shells)
    throw InputError("the preset '" + P.name + "' (uniform hex layers) needs the shells path (a sphere-like object)",
                     "use another preset for this object");

  // One mesh serves every datum of the band: it is sized for the highest angular degree among
  // them.
  std::vector<ModeTransfer> results(count);
  int degree = angular_degree;
  if (degree < 0) {
    degree = path == MeshPath::generic ? int(std::ceil(k_top * a)) + 2 : 0;
    if (path == MeshPath::shells)
      for (const NeumannData& g : data) degree = std::max(degree, estimate_angular_degree(g, radiator.center, a));
  }
  PmlSpec pml;
  pml.profile = P.pml_profile;
  pml.inner_radius = (multipole ? P.projection_radius : P.sample_outer) * a * (1 + P.pml_gap);
  // The hex shells grade their PML layers towards R_pml, which resolves the steep stretch of a
  // PML much thinner than the wavelength. Tetrahedra have uniform PML layers, so there the PML is
  // made at least a quarter wavelength thick instead (cheap: at low ka the elements are large).
  // Measured on the generic sphere at ka = 0.3 with 0.5a: 2.5 % (n = 0) to 160 % (n = 3).
  // Simplices of degree ≤ 2 only: P3 tetrahedra with deal.II 9.4's simplex quadrature crashed
  // here (reference preset), so the generic path keeps P2 and the preset's points per wavelength;
  // h_simplex is its far-field element size.
  const int simplex_degree = std::min(P.fe_degree, 2);
  const double h_simplex = simplex_degree * lambda / P.points_per_wavelength;
  // At high ka the 0.5a is capped in wavelengths (generic_pml_max_wavelengths): the tetrahedra
  // are sized by the wavelength there, so a thicker PML only adds unknowns. The cap is never
  // below generic_pml_layers far-field elements (P2: 2λ/ppw each), or the PML's elements would
  // shrink below the far field's (on draft's 8 points per wavelength: 3 layers of λ/4).
  double pml_thickness = P.pml_thickness * a;
  if (path == MeshPath::generic) {
    if (P.generic_pml_max_wavelengths > 0)
      pml_thickness =
          std::min(pml_thickness, std::max(P.generic_pml_max_wavelengths * lambda, P.generic_pml_layers * h_simplex));
    pml_thickness = std::max(pml_thickness, P.generic_pml_wavelengths * lambda_longest);
  }
  pml.outer_radius = pml.inner_radius + pml_thickness;
  const double h_wave = P.fe_degree * lambda / P.points_per_wavelength;

  std::unique_ptr<HelmholtzPmlSolver> solver;
  // The highest degree the air mesh resolves on the expansion's sphere. The tetrahedra's size
  // there depends on gmsh's grading from the object (not bounded here), so the generic path
  // keeps every degree its expansion grows to.
  int resolved_degree = kMaxExpansionDegree;
  if (path == MeshPath::shells) {
    ShellsMeshSpec spec;
    spec.center = radiator.center;
    spec.body_radius = radiator.sphere_radius;
    spec.fe_degree = P.fe_degree;
    spec.pml = pml;
    spec.layer_radii = shell_layer_radii(spec.body_radius, pml.inner_radius, pml.outer_radius, h_wave,
                                         P.max_layer_ratio, P.pml_layers, P.uniform_layers);
    // Angle per cell ≈ (π/2)/s; nodes per angular wavelength 2π/N = 4 s p / N ≥ points-per-order,
    // and the tangential size at R_pml no coarser than the wavelength allows for modes that
    // radiate (N ≥ ka).
    const int n_eff = std::max(degree, 1);
    const int s_order = int(std::ceil(P.angular_points_per_order * n_eff / (4.0 * P.fe_degree)));
    const int s_wave = int(std::ceil((M_PI / 2) * std::min(k_top * a, double(n_eff)) / k_top / h_wave));
    spec.cells_per_cube_edge = std::max({P.min_cells_per_cube_edge, s_order, s_wave});
    // The equiangular cube sphere has 4 s p nodes around a great circle; a wave with fewer than
    // kResolvedNodesPerWavelength of them per wavelength is not one the FEM represents.
    resolved_degree = 4 * spec.cells_per_cube_edge * P.fe_degree / kResolvedNodesPerWavelength;
    solver = HelmholtzPmlSolver::on_concentric_shells(spec, options.solver);
  } else {
    AcousticDomainSpec spec;
    spec.center = radiator.center;
    spec.pml_inner_radius = pml.inner_radius;
    spec.outer_radius = pml.outer_radius;
    spec.wavelength = lambda;
    spec.points_per_wavelength = P.points_per_wavelength;
    spec.element_order = simplex_degree;
    // Tetrahedra cannot grade across the PML as the hex layers do: a few uniform layers (the
    // hex path's count, uniform, made about 1M unknowns on a 0.1 m sphere).
    spec.pml_layers = P.generic_pml_layers;
    // Near the object fields vary on the object's scale: refine there (graded away from it).
    spec.surface_size_factor = std::min(1.0, P.max_layer_ratio * a / h_simplex);
    spec.open_screen = radiator.open_screen;
    // A screen's air mesh needs faces that resolve the sound near the object and the data's
    // variation, not the modal mesh's elements (20k on the default can, 3.7 mm, 419k unknowns at
    // 55 Hz): remesh the surface when that is at least twice as coarse.
    TriMesh acoustic_surface;
    const TriMesh* surface = &radiator.surface;
    if (radiator.open_screen && band.structural_wavelength > 0 && !options.keep_object_triangles) {  // 0: unknown
      const double h_surface = std::min({P.max_layer_ratio * a, band.structural_wavelength / 8, h_simplex});
      if (h_surface > 2 * mean_edge_length(radiator.surface, build_edge_topology(radiator.surface))) {
        acoustic_surface = remesh_surface(radiator.surface, h_surface, P.free_edge_ratio);
        surface = &acoustic_surface;
        spdlog::debug("transfer: screen remeshed at {:.3g} mm: {} -> {} triangles", h_surface * 1e3,
                      radiator.surface.num_triangles(), acoustic_surface.num_triangles());
      }
    }
    const double t_mesh = wall_seconds();
    const TetDomainMesh mesh = make_acoustic_domain(*surface, spec);
    spdlog::debug("transfer: air mesh {:.1f} s", wall_seconds() - t_mesh);
    solver = HelmholtzPmlSolver::on_tetrahedra(mesh, radiator.center, pml, simplex_degree, options.solver);
  }

  // Refuse, before factorizing, a job that will not fit.
  const double need = solver->estimate_factor_bytes(), have = available_memory_bytes();
  if (have > 0 && need > 0.8 * have) {
    std::ostringstream s;
    s << "the acoustic solve at " << omega_max / (2 * M_PI) << " Hz needs about " << need / 1e9 << " GB for "
      << solver->unknowns() << " unknowns; this machine has " << have / 1e9 << " GB available";
    throw InputError(s.str(), "use --preset draft, fewer or lower modes (--fmax when computing modes), or a machine "
                              "with more memory");
  }
  // Held-out directions: a fixed pseudo-random set, fitted directly, against the grid's
  // bilinear interpolation of Ψ1.
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> held_out(48);
  for (auto& d : held_out) d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();

  // The map of solution `index` of the solver (datum `slot` of the band, at omega).
  auto map_mode = [&](int index, size_t slot, double omega) {
    const double k = omega / c;
    ModeTransfer& out = results[slot];
    // With multipole sampling the shells cost nothing, so at low ka they reach out to kR = 20,
    // where Ψ1 dominates the samples: close in, the fit would extract the far field from
    // samples dominated by (kR)^{-n} near-field terms and amplify their errors.
    const double r_outer = multipole ? std::max(P.sample_outer * a, 20.0 / k) : P.sample_outer * a;
    const std::vector<double> preset_radii = geometric_radii(P.sample_inner * a, r_outer, P.sample_radii);
    out.path = path;
    out.angular_degree = degree;
    out.stats = solver->stats();
    out.surface_power = solver->radiated_power(index, omega, options.medium.air_density);
    out.radiated_power = out.surface_power;
    if (slot < band.vtu_paths.size() && !band.vtu_paths[slot].empty()) solver->write_vtu(index, band.vtu_paths[slot]);
    const double t_map = wall_seconds();
    std::unique_ptr<OutgoingExpansion> expansion;
    if (multipole) {
      // Degrees above n_max alias into the lower ones in the projection, the radiating ones
      // included, so n_max grows while the two highest degrees hold more than the floor and
      // still fall. A weakly radiating mode's field at R_s is mostly evanescent and of high
      // degree (the can at 1574 Hz: a quarter of it in degrees 12–14, 2.5e-2 still at 18); past
      // that its degrees level off at the FEM solution's error there (3e-3 per degree from
      // degree 27 to 48), which more degrees would only copy.
      int n_max = std::min(degree + int(std::ceil(1.5 * k * a)) + 6, kMaxExpansionDegree);
      for (double previous_tail = HUGE_VAL;;) {
        auto grown = std::make_unique<OutgoingExpansion>(*solver, index, radiator.center, P.projection_radius * a,
                                                         k, n_max, P.expansion_floor, resolved_degree);
        if (expansion && grown->tail_fraction() > 0.5 * previous_tail) break;  // levelled off: keep the smaller
        expansion = std::move(grown);
        previous_tail = expansion->tail_fraction();
        if (previous_tail <= P.expansion_floor || n_max == kMaxExpansionDegree) break;
        n_max = std::min(n_max + 8, kMaxExpansionDegree);
      }
      if (expansion->tail_fraction() > P.expansion_floor)
        spdlog::info("mode at {:.1f} Hz: its outgoing expansion at {:.3g} m levels off at {:.1e} in degrees {}-{} (floor "
                     "{:.0e}: the FEM solution's error there, or a near field finer than the expansion); the map "
                     "holds what it resolves",
                     omega / (2 * M_PI), P.projection_radius * a, expansion->tail_fraction(),
                     expansion->max_degree() - 1, expansion->max_degree(), P.expansion_floor);
      out.expansion_tail = expansion->tail_fraction();
      // W from the far-field flux of the expansion: at low ka the surface integral ½Re∮p v̄_n takes
      // the small real part of a mostly reactive p and loses digits (the two agree by energy
      // conservation; both are reported).
      out.radiated_power = expansion->radiated_power(options.medium.air_density, c);
    }
    // Terms and radii of this mode's fit: the preset's, when its terms predict every left-out
    // radius to its fit tolerance on the held-out directions. Otherwise (multipole sampling)
    // as many as the field needs: the expanded field is a finite sum of outgoing waves of degree
    // ≤ N, which M = N + 1 terms hold exactly (h_n(x) = h_0(x) Σ_{j≤n} b_nj x^{−j}), so the fit
    // may use that many, on M + 2 radii, and leave-one-out takes the fewest that do. A weakly
    // radiating mode (its faces nearly cancel, e.g. the can's above 1.5 kHz) is all high degree
    // near the object, where the preset's few terms could not follow it (fit residuals
    // 0.26–0.84 at M ≤ 4). On exact outgoing data the fit holds to 1e-9 up to M = 21 despite the
    // condition numbers (test FfatFit.HighDegreeOutgoingFieldIsHeldByDegreePlusOneTerms).
    // Past kMaxFfatTerms the innermost radius moves out until the degrees the terms cannot hold
    // fall below the fit tolerance there (they decay like (kR)^{−n−1}): the map then starts
    // further out, which its radii record.
    const double t_expanded = wall_seconds();
    int max_terms = options.terms > 0 ? options.terms : P.max_terms;
    std::vector<double> radii = preset_radii;
    if (multipole) {
      // A forced M holds degrees < M exactly and none above: the map starts where the expanded
      // field's degrees ≥ M are below the fit tolerance, as a chosen M's does past its terms.
      bool extend = options.terms > 0 && (options.terms + 1 > int(radii.size()) ||
                                          expansion->share_from_degree(options.terms, P.sample_inner * a) > P.fit_tolerance);
      if (options.terms == 0) {
        int preset_terms = 0;
        double loo = 0;
        choose_terms_and_fit(k, radii, expansion->pressure(radii, held_out), P, P.max_terms, &preset_terms, &loo);
        extend = loo > P.fit_tolerance;
        if (extend) {
          max_terms = std::clamp(expansion->highest_degree() + 1, P.max_terms, kMaxFfatTerms);
          spdlog::debug("mode at {:.1f} Hz: {} terms predict a left-out radius to {:.1e} only (tolerance {:.0e}); up "
                        "to {} terms (expansion degree {})",
                        omega / (2 * M_PI), preset_terms, loo, P.fit_tolerance, max_terms,
                        expansion->highest_degree());
        }
      }
      if (extend) {
        double r_inner = P.sample_inner * a;
        while (expansion->share_from_degree(max_terms, r_inner) > P.fit_tolerance && r_inner < 0.5 * r_outer)
          r_inner *= 1.05;
        if (r_inner > P.sample_inner * a)
          spdlog::info("mode at {:.1f} Hz: its near field holds degrees up to {} at {:.3g} m; its map starts at "
                       "{:.3g} m ({:.2f} a), where {} terms hold it to {:.0e}",
                       omega / (2 * M_PI), expansion->highest_degree(), P.sample_inner * a, r_inner, r_inner / a,
                       max_terms, P.fit_tolerance);
        // A forced M needs M + 1 radii; a chosen one M + 2 (leave-one-out keeps M + 1).
        const int needed = options.terms > 0 ? max_terms + 1 : max_terms + 2;
        radii = geometric_radii(r_inner, r_outer, std::max(needed, int(radii.size())));
      }
    }
    const Eigen::MatrixXcd held_samples = multipole ? expansion->pressure(radii, held_out)
                                                    : sample_pressure(*solver, index, radiator.center, radii, held_out);

    // Angular grid: start from the data's degree (≈ 4 nodes per angular wavelength in θ), double
    // until the held-out error is met.
    int ntheta = std::max(9, 2 * (degree + 2) + 1);
    FfatModeMap& map = out.map;
    const double t_terms = wall_seconds();
    for (int refinement = 0;; ++refinement) {
      const double t_grid = wall_seconds();
      const int nphi = 2 * (ntheta - 1);
      const std::vector<double> theta = ffat_theta_grid(ntheta), phi = ffat_phi_grid(nphi);
      const Eigen::MatrixXcd samples =
          multipole ? expansion->pressure_on_grid(radii, theta, phi)
                    : sample_pressure(*solver, index, radiator.center, radii, ffat_grid_directions(ntheta, nphi));
      const double t_sampled = wall_seconds();
      int terms = options.terms;
      const FfatFit fit =
          terms > 0 ? fit_ffat(k, radii, samples, terms) : choose_terms_and_fit(k, radii, samples, P, max_terms, &terms);
      map.frequency_hz = omega / (2 * M_PI);
      map.wavenumber = k;
      map.theta = theta;
      map.phi = phi;
      map.radii = radii;
      map.psi.assign(size_t(terms), Eigen::MatrixXcd(ntheta, nphi));
      for (int j = 0; j < terms; ++j)
        for (int t = 0; t < ntheta; ++t)
          for (int f = 0; f < nphi; ++f) map.psi[size_t(j)](t, f) = fit.psi(j, t * nphi + f);
      map.fit_residual = fit.relative_residual;
      map.fit_condition = fit.condition;
      map.unknowns = out.stats.unknowns;
      out.extra_term = terms >= 2 ? extra_term_contribution(fit, k, radii, samples) : 0.0;

      const FfatFit direct = fit_ffat(k, radii, held_samples, terms);
      double err = 0, scale = 0;
      for (size_t d = 0; d < held_out.size(); ++d) {
        const auto [theta_d, phi_d] = direction_angles(held_out[d]);
        err = std::max(err, std::abs(map.psi_at(1, theta_d, phi_d) - direct.psi(0, Eigen::Index(d))));
        scale = std::max(scale, std::abs(direct.psi(0, Eigen::Index(d))));
      }
      out.angular_error = scale > 0 ? err / scale : 0;
      spdlog::debug("mode at {:.1f} Hz: grid {}x{}: sampled in {:.1f} s, fitted and checked in {:.1f} s", omega / (2 * M_PI),
                    ntheta, nphi, t_sampled - t_grid, wall_seconds() - t_sampled);
      if (out.angular_error <= P.angular_tolerance || refinement >= P.max_grid_refinements) break;
      ntheta = 2 * ntheta - 1;
    }
    if (out.angular_error > P.angular_tolerance)
      spdlog::warn("mode at {:.1f} Hz: held-out angular interpolation error {:.2e} above the preset's {:.1e} after {} "
                   "grid refinements",
                   map.frequency_hz, out.angular_error, P.angular_tolerance, P.max_grid_refinements);
    spdlog::debug("mode at {:.1f} Hz: map in {:.1f} s: expansion {:.1f} s, terms and radii {:.1f} s, grids {:.1f} s",
                  omega / (2 * M_PI), wall_seconds() - t_map, t_expanded - t_map, t_terms - t_expanded,
                  wall_seconds() - t_terms);
  };

  // Distinct frequencies (a degenerate multiplet shares one), ascending; the factorization is
  // made at the one nearest the band's geometric middle, and the others are solved near it.
  std::vector<double> frequencies(band.omegas);
  std::sort(frequencies.begin(), frequencies.end());
  frequencies.erase(std::unique(frequencies.begin(), frequencies.end()), frequencies.end());
  size_t factor = 0;
  const double middle = std::sqrt(omega_min * omega_max);
  for (size_t f = 1; f < frequencies.size(); ++f)  // the lower of two equally near (to rounding)
    if (std::abs(std::log(frequencies[f] / middle)) < std::abs(std::log(frequencies[factor] / middle)) - 1e-12)
      factor = f;
  std::vector<size_t> order{factor};
  for (size_t f = 0; f < frequencies.size(); ++f)
    if (f != factor) order.push_back(f);

  double factored = 0;  // the angular frequency of the current factorization (0: none)
  auto factorize_at = [&](double omega) {
    if (factored == omega) return;
    solver->factorize(omega / c, c);
    factored = omega;
  };
  double unshared = wall_seconds() - t_start;  // mesh and set-up, charged to the first modes solved
  for (const size_t f : order) {
    const double omega = frequencies[f];
    std::vector<size_t> slots;
    for (size_t i = 0; i < count; ++i)
      if (band.omegas[i] == omega && to_solve(i)) slots.push_back(i);
    const double t_group = wall_seconds();
    if (f == factor) factorize_at(omega);
    if (slots.empty()) {
      unshared += wall_seconds() - t_group;
      continue;
    }
    std::vector<NeumannData> group;
    for (const size_t i : slots) group.push_back(data[i]);
    bool solved = false;
    if (f != factor && P.band_max_iterations > 0) {
      factorize_at(frequencies[factor]);
      solved = solver->solve_near(omega / c, group, P.band_tolerance, P.band_max_iterations);
      if (!solved)
        spdlog::info("transfer: {:.1f} Hz: GMRES on the {:.1f} Hz factorization did not reach {:.0e} in {} "
                     "iterations (it reached {:.1e}); factorizing at {:.1f} Hz",
                     omega / (2 * M_PI), frequencies[factor] / (2 * M_PI), P.band_tolerance, P.band_max_iterations,
                     solver->stats().max_relative_residual, omega / (2 * M_PI));
    }
    if (!solved) {
      factorize_at(omega);
      solver->solve(group);
    }
    const HelmholtzStats& st = solver->stats();
    spdlog::debug("transfer: {:.1f} Hz solved in {:.1f} s ({}): set-up {:.1f} s, assembly {:.1f} s, factorization "
                  "{:.1f} s, solve {:.1f} s",
                  omega / (2 * M_PI), wall_seconds() - t_group + unshared,
                  st.iterations > 0 ? std::to_string(st.iterations) + " GMRES iterations" : std::string("direct"),
                  st.setup_seconds, st.assemble_seconds, st.factor_seconds, st.solve_seconds);
    for (size_t j = 0; j < slots.size(); ++j) {
      map_mode(int(j), slots[j], omega);
      results[slots[j]].factored_at_hz = factored / (2 * M_PI);
    }
    // The group's modes share its wall time (and the band's set-up, when they are the first).
    const double seconds = (wall_seconds() - t_group + unshared) / double(slots.size());
    unshared = 0;
    for (const size_t i : slots) {
      results[i].seconds = results[i].map.solve_seconds = seconds;
      if (on_done) on_done(i, results[i]);
    }
  }
  return results;
}

std::vector<ModeTransfer> transfer_modes(const Radiator& radiator, double omega, const std::vector<NeumannData>& data,
                                         const TransferOptions& options, int angular_degree,
                                         const std::vector<std::string>& vtu_paths, double structural_wavelength) {
  TransferBand band;
  band.omegas.assign(data.size(), omega);
  band.data = data;
  band.vtu_paths = vtu_paths;
  band.structural_wavelength = structural_wavelength;
  return transfer_band(radiator, band, options, angular_degree);
}

ModeTransfer transfer_one(const Radiator& radiator, double omega, const NeumannData& g, const TransferOptions& options,
                          int angular_degree, const std::string& vtu_path) {
  return transfer_modes(radiator, omega, {g}, options, angular_degree, {vtu_path}).front();
}

namespace {

// The algorithm's revision, raised whenever a change alters the maps computed from the same
// arguments, so that a sidecar of older code is recomputed rather than reused. 2: the fit
// weighted per radius; 3: up to highest_degree + 1 terms (multipole sampling) where the
// preset's terms fail; 4: the generic PML capped in wavelengths at high ka; 5: frequency bands
// (one mesh, one factorization, GMRES near it); 6: a forced M's map starts where the degrees ≥ M
// are below the fit tolerance; 7: the shells path's expansion drops the degrees finer than its
// cube sphere resolves.
constexpr int kTransferAlgorithmRevision = 7;

// Identity of the code and arguments a finished mode depends on: a rerun reuses a sidecar mode
// only when this matches.
std::string options_key(const TransferOptions& o, const std::string& source_sha) {
  const TransferPreset& p = o.preset;
  std::ostringstream s;
  s.precision(17);
  s << "revision " << kTransferAlgorithmRevision << '|' << source_sha << '|' << p.name << '|' << p.fe_degree << '|'
    << p.points_per_wavelength << '|'
    << p.max_layer_ratio << '|' << p.angular_points_per_order << '|' << p.min_cells_per_cube_edge << '|'
    << p.sample_inner << '|' << p.sample_outer << '|' << p.sample_radii << '|' << p.max_terms << '|'
    << p.fit_tolerance << '|' << p.band_width << '|' << p.band_max_iterations << '|' << p.band_tolerance << '|' << p.pml_gap << '|' << p.pml_thickness << '|' << p.pml_layers << '|' << p.generic_pml_layers << '|' << p.generic_pml_wavelengths << '|' << p.generic_pml_max_wavelengths << '|' << p.free_edge_ratio << '|' << o.keep_object_triangles << '|'
    << to_string(p.pml_profile) << '|' << p.angular_tolerance << '|' << p.max_grid_refinements << '|' << p.uniform_layers << '|' << to_string(o.mesh_path) << '|'
    << to_string(o.solver) << '|' << o.terms << '|' << o.open_shell_surrogate << '|' << o.surrogate_thickness << '|' << o.medium.sound_speed << '|' << o.medium.air_density << '|' << o.seed;
  return s.str();
}

std::string sidecar_mode_path(const std::string& dir, int i) {
  char name[32];
  std::snprintf(name, sizeof name, "mode_%05d.h5", i);
  return (fs::path(dir) / name).string();
}

bool read_sidecar_mode(const std::string& path, const std::string& key, FfatModeMap* map, double* damping) {
  if (!fs::exists(path)) return false;
  try {
    const h5::File f = h5::File::open_read(path);
    if (!f.has_attr("/", "options_key") || f.attr_string("/", "options_key") != key) return false;
    *map = read_ffat_mode(f, 0);
    *damping = f.attr_double("/", "radiation_damping");
    return true;
  } catch (const std::exception&) {
    return false;  // a damaged sidecar mode is recomputed
  }
}

}  // namespace

void run_transfer(const std::string& modes_path, const std::string& out_path, const TransferOptions& options,
                  TransferReport* report) {
  TransferReport local;
  if (!report) report = &local;
  *report = TransferReport();
  require_writable_output(out_path);
  const ModalModel model = read_modal_model(modes_path);
  const int r = model.num_modes();
  if (r == 0) throw InputError(modes_path + ": the modal model has no modes", "compute modes with `shellsound modes`");
  for (int i = 0; i < r; ++i) {
    const double f = model.frequency_hz(i);
    if (!(f > 0) || !std::isfinite(f))
      throw InputError(modes_path + ": mode " + std::to_string(i) + " has frequency " + std::to_string(f) +
                           " Hz (zero, negative or NaN)",
                       "remove rigid and invalid modes from /modes (a free body's 6 rigid modes must not be stored)");
    if (!model.shapes[size_t(i)].allFinite())
      throw InputError(modes_path + ": mode " + std::to_string(i) + " has NaN or infinite entries in /modes/shapes",
                       "recompute the modal model");
  }
  // What radiates (checked before anything is written): the closed surface itself; an open
  // shell's mid-surface as a two-sided screen (each face sees φ·n with its own normal); or its
  // thickened surrogate carrying the mid-surface displacements.
  if (!model.closed && build_edge_topology(model.mesh).num_boundary_edges == 0)
    throw InputError(modes_path + ": the model says the shell is open (/mesh closed = false), but its surface is closed",
                     "fix the flag (a closed surface radiates from its outside only), or give the open shell's mesh");
  const bool use_surrogate = !model.closed && options.open_shell_surrogate;
  ThickenedShell surrogate;
  double surrogate_t = 0;
  if (use_surrogate) {
    const double t = surrogate_t = options.surrogate_thickness > 0 ? options.surrogate_thickness
                                                     : 0.02 * make_radiator(model.mesh).bounding_radius;
    surrogate = thicken_open_shell(model.mesh, t);
    spdlog::warn("transfer: open shell: both faces radiate through a surrogate {:.3g} mm thick ({} triangles); "
                 "its error is O(t^0.8) (+3 % at 2 % of the radius on the oscillating disk, docs/validation.md, \"The thickened surrogate\")",
                 t * 1e3, surrogate.surface.num_triangles());
  } else if (!model.closed) {
    spdlog::info("transfer: open shell: both faces radiate, the mid-surface meshed as a two-sided screen");
  }
  const TriMesh& surface = use_surrogate ? surrogate.surface : model.mesh;
  const Radiator radiator = make_radiator(surface);
  const SurfaceLocator locator(surface, use_surrogate ? surrogate.flux_scale : std::vector<double>());
  auto shape_on_surface = [&](int i) {
    if (!use_surrogate) return model.shapes[size_t(i)];
    RowMatrixX3d s(surface.num_vertices(), 3);
    for (int v = 0; v < surface.num_vertices(); ++v)
      s.row(v) = model.shapes[size_t(i)].row(surrogate.source_vertex[size_t(v)]);
    return s;
  };
  const std::string sha = source_modes_sha256(model);
  const std::string key = options_key(options, sha);
  const std::string sidecar = out_path + ".partial";
  const int rank = mpi_rank(), size = mpi_size();
  if (rank == 0) {
    fs::create_directories(sidecar);
    // The sidecar belongs to one modal model: refuse to mix.
    const std::string manifest = (fs::path(sidecar) / "source_modes_sha256").string();
    if (fs::exists(manifest)) {
      std::ifstream in(manifest);
      std::string old;
      in >> old;
      if (old != sha)
        throw InputError(sidecar + " holds modes of a different modal model (sha256 " + old.substr(0, 12) +
                             "..., this one " + sha.substr(0, 12) + "...)",
                         "delete " + sidecar + " or write to another output path");
    } else {
      write_atomically(manifest, [&](const std::string& tmp) { std::ofstream(tmp) << sha << '\n'; });
    }
  }
  mpi_barrier();

  // Degenerate multiplets (eigenvalues equal to 1e-8, i.e. wavenumbers to 5e-9) are one
  // frequency group, solved at its first mode's frequency; consecutive groups within
  // (1 + band_width) of a band's lowest frequency are one band (transfer_band: one mesh, one
  // factorization). Bands, not modes, are spread over the ranks.
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < r; ++i) {
    if (groups.empty() || std::abs(model.eigenvalues[i] - model.eigenvalues[groups.back().front()]) >
                              1e-8 * model.eigenvalues[i])
      groups.emplace_back();
    groups.back().push_back(i);
  }
  std::vector<std::vector<size_t>> bands;  // group indices
  for (size_t g = 0; g < groups.size(); ++g) {
    if (bands.empty() || model.frequency_hz(groups[g].front()) >
                             (1 + options.preset.band_width) * model.frequency_hz(groups[bands.back().front()].front()))
      bands.emplace_back();
    bands.back().push_back(g);
  }
  for (int i : options.only_modes)
    if (i < 0 || i >= r)
      throw InputError("--modes " + std::to_string(i) + ": " + modes_path + " has modes 0.." + std::to_string(r - 1),
                       "pick mode indices below " + std::to_string(r));
  // --modes: a group is solved when it holds a chosen mode (its other modes share the solve).
  auto group_chosen = [&](size_t g) {
    if (options.only_modes.empty()) return true;
    for (int i : groups[g])
      if (std::find(options.only_modes.begin(), options.only_modes.end(), i) != options.only_modes.end()) return true;
    return false;
  };
  int mine = 0;
  for (size_t b = size_t(rank); b < bands.size(); b += size_t(size))
    for (size_t g : bands[b])
      if (group_chosen(g)) mine += int(groups[g].size());
  spdlog::info("transfer: {} modes in {} frequency groups and {} bands (width {:g}), rank {} of {} solves bands {}, {}, "
               "... ({} modes)",
               r, groups.size(), bands.size(), options.preset.band_width, rank, size, rank, rank + size, mine);
  Progress progress("transfer", mine, 0.0);
  const double rho = options.medium.air_density;
  for (size_t b = size_t(rank); b < bands.size(); b += size_t(size)) {
    // The band's every mode sizes its mesh; the chosen ones not in the sidecar are solved.
    std::vector<int> modes;
    std::vector<char> solve;
    int reused = 0;
    for (size_t g : bands[b])
      for (int i : groups[g]) {
        modes.push_back(i);
        FfatModeMap cached;
        double damping = 0;
        const bool chosen = group_chosen(g);
        const bool done = chosen && read_sidecar_mode(sidecar_mode_path(sidecar, i), key, &cached, &damping);
        reused += done;
        solve.push_back(chosen && !done);
      }
    report->reused += reused;
    if (std::find(solve.begin(), solve.end(), 1) == solve.end()) {
      if (reused > 0) progress.update(report->reused + report->solved);
      continue;
    }
    if (options.stop_after > 0 && report->solved >= options.stop_after) {
      spdlog::info("transfer: stopped after {} new modes as asked; rerun to finish ({} is kept)", report->solved,
                   sidecar);
      break;
    }
    TransferBand band;
    band.solve = solve;
    band.structural_wavelength = HUGE_VAL;  // the band's shortest
    std::vector<std::shared_ptr<const RowMatrixX3d>> shapes;
    for (size_t g : bands[b])
      for (int i : groups[g]) {
        shapes.push_back(std::make_shared<const RowMatrixX3d>(shape_on_surface(i)));
        const RowMatrixX3d* shape = shapes.back().get();
        band.omegas.push_back(std::sqrt(model.eigenvalues[groups[g].front()]));  // the group's frequency
        const double w = std::sqrt(model.eigenvalues[i]);
        // ∂p/∂n_body = ρ ω² (φ · n) at unit modal amplitude (docs/theory.md §0); on a screen
        // n is the face's own normal (opposite on its two sides), elsewhere the surface's.
        if (radiator.open_screen)
          band.data.push_back([&locator, shape, rho, w](const Eigen::Vector3d& x, const Eigen::Vector3d& n) {
            return cplx(rho * w * w * locator.value(*shape, x).dot(n));
          });
        else
          band.data.push_back([&locator, shape, rho, w](const Eigen::Vector3d& x, const Eigen::Vector3d&) {
            return cplx(rho * w * w * locator.normal_component(*shape, x));
          });
        band.vtu_paths.emplace_back();
        if (!options.vtu_dir.empty() &&
            (options.vtu_modes.empty() ||
             std::find(options.vtu_modes.begin(), options.vtu_modes.end(), i) != options.vtu_modes.end())) {
          fs::create_directories(options.vtu_dir);
          char name[40];
          std::snprintf(name, sizeof name, "pressure_mode_%05d.vtu", i);
          band.vtu_paths.back() = (fs::path(options.vtu_dir) / name).string();
        }
        band.structural_wavelength =
            std::min(band.structural_wavelength, modal_surface_wavelength(model.mesh, model.shapes[size_t(i)]));
      }
    // Each mode is written to the sidecar as soon as its map is done.
    auto finished = [&](size_t slot, const ModeTransfer& solved) {
      const int i = modes[slot];
      ModeTransfer t = solved;
      // Each map carries its own mode's frequency (a group's differ by at most 5e-9).
      t.map.frequency_hz = model.frequency_hz(i);
      t.map.wavenumber = 2 * M_PI * t.map.frequency_hz / options.medium.sound_speed;
      const double w = std::sqrt(model.eigenvalues[i]);
      const double damping = 2 * t.radiated_power / (w * w);  // d_rad = 2W/ω² (docs/theory.md §11.1)
      std::string how;
      if (t.stats.iterations > 0)
        how = fmt::format(", {} GMRES iterations on the {:.1f} Hz factorization", t.stats.iterations, t.factored_at_hz);
      int group_size = 0;
      for (size_t j = 0; j < modes.size(); ++j) group_size += band.omegas[j] == band.omegas[slot] && solve[j];
      if (group_size > 1) how += ", one solve for " + std::to_string(group_size) + " modes";
      // "factors": the bytes of the factorization its solve used (a GMRES mode's is its band's).
      spdlog::info("mode {} ({:.1f} Hz, {} path{}): {} unknowns, {:.1f} s, M = {}, grid {}x{}, fit residual {:.1e}, "
                   "d_rad {:.3e} 1/s, factors {:.2f} GB",
                   i, t.map.frequency_hz, to_string(t.path), how, t.stats.unknowns, t.seconds, t.map.terms(),
                   t.map.theta.size(), t.map.phi.size(), t.map.fit_residual, damping, t.stats.factor_bytes / 1e9);
      write_atomically(sidecar_mode_path(sidecar, i), [&](const std::string& tmp) {
        h5::File f = h5::File::create(tmp);
        f.set_attr("/", "options_key", key);
        f.set_attr("/", "radiation_damping", damping);
        write_ffat_mode(f, 0, t.map);
      });
      ++report->solved;
      progress.update(report->reused + report->solved);
    };
    transfer_band(radiator, band, options, -1, finished);
  }
  spdlog::info("transfer: reused {} of {} modes", report->reused, mine);
  mpi_barrier();
  if (options.stop_after > 0 && report->reused + report->solved < mine) return;
  if (rank != 0) return;
  FfatMaps maps;
  maps.center = radiator.center;
  maps.bounding_radius = radiator.bounding_radius;
  maps.sound_speed = options.medium.sound_speed;
  maps.air_density = options.medium.air_density;
  maps.source_modes_sha256 = sha;
  maps.code_version = SHELLSOUND_VERSION;
  maps.provenance["preset"] = options.preset.name;
  maps.provenance["mesh_path"] = to_string(options.mesh_path);
  maps.provenance["solver"] = to_string(options.solver);
  maps.provenance["pml_profile"] = to_string(options.preset.pml_profile);
  maps.provenance["mpi_ranks"] = std::to_string(size);
  if (use_surrogate) maps.provenance["open_shell_surrogate_thickness"] = std::to_string(surrogate_t);
  else if (!model.closed) maps.provenance["open_shell"] = "two-sided screen";
  for (int i = 0; i < r; ++i) {
    FfatModeMap map;
    double damping = 0;
    if (read_sidecar_mode(sidecar_mode_path(sidecar, i), key, &map, &damping)) {
      maps.modes.push_back(std::move(map));
      maps.radiation_damping.push_back(damping);
    } else if (options.only_modes.empty()) {
      throw NumericalError("transfer: mode " + std::to_string(i) + " is missing from " + sidecar +
                           " after all ranks finished");
    }
  }
  if (int(maps.modes.size()) < r) {  // --modes: the others are still to come
    spdlog::info("transfer: the chosen modes are done; {} of {} modes are in {} (rerun without --modes to finish and "
                 "write {})",
                 maps.modes.size(), r, sidecar, out_path);
    return;
  }
  write_ffat_file(maps, out_path);
  fs::remove_all(sidecar);
  report->complete = true;
  spdlog::info("transfer: wrote {} ({} modes, {:.1f} MB of maps)", out_path, r, ffat_bytes(maps) / 1e6);
}

std::vector<SurrogateStep> surrogate_thickness_study(const ModalModel& model, int mode, const TransferOptions& options,
                                                     double t0, double tolerance, int max_halvings) {
  if (model.closed) throw InputError("the surrogate study needs an open shell", "pass an open shell's modal model");
  if (mode < 0 || mode >= model.num_modes())
    throw InputError("mode " + std::to_string(mode) + " is not in the model", "pick a mode index below " +
                                                                                std::to_string(model.num_modes()));
  const double omega = std::sqrt(model.eigenvalues[mode]);
  const double rho = options.medium.air_density;
  std::mt19937 rng(options.seed + 1);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> directions(200);
  for (auto& d : directions) d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  std::vector<SurrogateStep> steps;
  std::vector<double> previous;
  double t = t0;
  for (int h = 0; h <= max_halvings; ++h, t /= 2) {
    const ThickenedShell surrogate = thicken_open_shell(model.mesh, t);
    const Radiator radiator = make_radiator(surrogate.surface);
    const SurfaceLocator locator(surrogate.surface, surrogate.flux_scale);
    RowMatrixX3d shape(surrogate.surface.num_vertices(), 3);
    for (int v = 0; v < shape.rows(); ++v) shape.row(v) = model.shapes[size_t(mode)].row(surrogate.source_vertex[size_t(v)]);
    const NeumannData g = [&](const Eigen::Vector3d& x, const Eigen::Vector3d&) {
      return cplx(rho * omega * omega * locator.normal_component(shape, x));
    };
    const ModeTransfer m = transfer_one(radiator, omega, g, options);
    std::vector<double> magnitude;
    for (const auto& d : directions) magnitude.push_back(std::abs(m.map.pressure(3 * radiator.bounding_radius * d)));
    SurrogateStep step;
    step.thickness = t;
    step.unknowns = m.stats.unknowns;
    step.seconds = m.seconds;
    if (!previous.empty()) {
      double diff = 0, scale = 0;
      for (size_t i = 0; i < magnitude.size(); ++i) {
        diff = std::max(diff, std::abs(magnitude[i] - previous[i]));
        scale = std::max(scale, magnitude[i]);
      }
      step.change = diff / scale;
    }
    spdlog::info("surrogate {:.3g} mm: |p| change {:.2e}, {} unknowns, {:.1f} s", t * 1e3, step.change,
                 step.unknowns, step.seconds);
    steps.push_back(step);
    if (step.change >= 0 && step.change < tolerance) break;
    previous = magnitude;
  }
  return steps;
}

}  // namespace shellsound::acoustics
