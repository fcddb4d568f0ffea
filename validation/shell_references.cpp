#include "validation/shell_references.h"

#include <Eigen/Dense>
#include <cmath>

namespace shellsound {
namespace {
constexpr double kPi = 3.141592653589793;
}

double sphere_lower_branch_hz(int n, double R, const Material& m) {
  const double nu = m.poisson_ratio, h = m.thickness;
  const double beta2 = h * h / (12 * R * R);
  const double cp = std::sqrt(m.youngs_modulus / (m.density * (1 - nu * nu)));
  const double lam = n * (n + 1.0);
  // Ω⁴ − Ω² B + C = 0 (docs/theory.md §4.1), Ω = ωR/c_p; the lower root.
  const double B = 1 + 3 * nu + lam + beta2 * (lam * lam + nu * lam - 1 + nu);
  const double C = (lam - 2) * (1 - nu * nu) +
                   beta2 * (lam * lam * lam - 4 * lam * lam + (5 - nu * nu) * lam - 2 * (1 - nu * nu));
  const double omega2 = 0.5 * (B - std::sqrt(B * B - 4 * C));
  return std::sqrt(omega2) * cp / (2 * kPi * R);
}

double sphere_torsional_hz(int n, double R, const Material& m) {
  return std::sqrt(m.youngs_modulus * (n - 1.0) * (n + 2.0) / (2 * (1 + m.poisson_ratio) * m.density * R * R)) /
         (2 * kPi);
}

double sphere_breathing_hz(double R, const Material& m) {
  return std::sqrt(2 * m.youngs_modulus / (m.density * (1 - m.poisson_ratio))) / (2 * kPi * R);
}

double plate_frequency_hz(double lambda_squared, double L, const Material& m) {
  const double h = m.thickness;
  const double D = m.youngs_modulus * h * h * h / (12 * (1 - m.poisson_ratio * m.poisson_ratio));
  return lambda_squared / (L * L) * std::sqrt(D / (m.density * h)) / (2 * kPi);
}

Eigen::VectorXd vertex_areas(const TriMesh& mesh) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(mesh.num_vertices());
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d p0 = mesh.vertices.row(mesh.triangles(t, 0)), p1 = mesh.vertices.row(mesh.triangles(t, 1)),
                          p2 = mesh.vertices.row(mesh.triangles(t, 2));
    const double area = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    for (int i = 0; i < 3; ++i) a[mesh.triangles(t, i)] += area / 3;
  }
  return a;
}

namespace {
// Orthonormal real spherical harmonic of degree l, order m (m < 0: sine part).
double real_harmonic(int l, int m, double theta, double phi) {
  const double p = std::sph_legendre(unsigned(l), unsigned(std::abs(m)), theta);  // includes normalization
  if (m == 0) return p;
  return std::sqrt(2.0) * p * (m > 0 ? std::cos(m * phi) : std::sin(-m * phi));
}
}  // namespace

std::vector<double> radial_degree_fractions(const TriMesh& mesh, const RowMatrixX3d& shape, int L) {
  const int N = mesh.num_vertices();
  const Eigen::VectorXd area = vertex_areas(mesh);
  const int nb = (L + 1) * (L + 1);
  Eigen::MatrixXd Y(N, nb);
  Eigen::VectorXd ur(N), w(N);
  for (int v = 0; v < N; ++v) {
    const Eigen::Vector3d x = mesh.vertices.row(v);
    const double r = x.norm();
    const Eigen::Vector3d xhat = x / r;
    ur[v] = shape.row(v).dot(xhat);
    w[v] = area[v] / (r * r);  // dΩ = dA / r²
    const double theta = std::acos(std::clamp(xhat.z(), -1.0, 1.0)), phi = std::atan2(xhat.y(), xhat.x());
    int col = 0;
    for (int l = 0; l <= L; ++l)
      for (int m = -l; m <= l; ++m) Y(v, col++) = real_harmonic(l, m, theta, phi);
  }
  const Eigen::VectorXd sw = w.cwiseSqrt();
  const Eigen::VectorXd c = (sw.asDiagonal() * Y).colPivHouseholderQr().solve(sw.cwiseProduct(ur));
  const double total = (w.array() * ur.array().square()).sum();
  std::vector<double> fractions(L + 1, 0.0);
  int col = 0;
  for (int l = 0; l <= L; ++l)
    for (int m = -l; m <= l; ++m, ++col) fractions[l] += c[col] * c[col] / total;
  return fractions;
}

double radial_fraction(const TriMesh& mesh, const RowMatrixX3d& shape) {
  const Eigen::VectorXd area = vertex_areas(mesh);
  double radial = 0, total = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d xhat = mesh.vertices.row(v).normalized();
    const double ur = shape.row(v).dot(xhat);
    radial += area[v] * ur * ur;
    total += area[v] * shape.row(v).squaredNorm();
  }
  return radial / total;
}

namespace {
// Fraction of the area-weighted norm of `shape` in the span of the given fields (columns of
// 3N-vectors), by weighted least squares.
double span_fraction(const TriMesh& mesh, const RowMatrixX3d& shape, const Eigen::MatrixXd& fields) {
  const int N = mesh.num_vertices();
  const Eigen::VectorXd area = vertex_areas(mesh);
  Eigen::VectorXd sw(3 * N), u(3 * N);
  for (int v = 0; v < N; ++v)
    for (int c = 0; c < 3; ++c) sw[3 * v + c] = std::sqrt(area[v]), u[3 * v + c] = shape(v, c);
  const Eigen::MatrixXd A = sw.asDiagonal() * fields;
  const Eigen::VectorXd b = sw.cwiseProduct(u);
  const Eigen::VectorXd coef = A.colPivHouseholderQr().solve(b);
  return (A * coef).squaredNorm() / b.squaredNorm();
}
}  // namespace

double breathing_fraction(const TriMesh& mesh, const RowMatrixX3d& shape) {
  Eigen::MatrixXd field(3 * mesh.num_vertices(), 1);
  for (int v = 0; v < mesh.num_vertices(); ++v) field.block<3, 1>(3 * v, 0) = mesh.vertices.row(v).normalized().transpose();
  return span_fraction(mesh, shape, field);
}

FieldMatch match_field(const Eigen::SparseMatrix<double>& vertex_mass, const std::vector<RowMatrixX3d>& shapes,
                       const Eigen::VectorXd& eigenvalues, const Eigen::VectorXd& field) {
  const Eigen::VectorXd Mt = vertex_mass * field;
  const double norm2 = field.dot(Mt);
  double captured = 0, weighted_lambda = 0;
  for (size_t i = 0; i < shapes.size(); ++i) {
    const double c = Eigen::Map<const Eigen::VectorXd>(shapes[i].data(), shapes[i].size()).dot(Mt);
    captured += c * c;
    weighted_lambda += c * c * eigenvalues[Eigen::Index(i)];
  }
  FieldMatch m;
  m.captured = captured / norm2;
  m.frequency_hz = captured > 0 ? std::sqrt(weighted_lambda / captured) / (2 * kPi) : 0;
  return m;
}

Eigen::MatrixXd torsional2_fields(const TriMesh& mesh) {
  // Gradients of the five quadratic harmonics xy, yz, zx, x²−y², x²+y²−2z².
  Eigen::MatrixXd fields(3 * mesh.num_vertices(), 5);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d x = mesh.vertices.row(v);
    const Eigen::Vector3d grads[5] = {{x.y(), x.x(), 0}, {0, x.z(), x.y()}, {x.z(), 0, x.x()},
                                      {2 * x.x(), -2 * x.y(), 0}, {2 * x.x(), 2 * x.y(), -4 * x.z()}};
    for (int k = 0; k < 5; ++k) fields.block<3, 1>(3 * v, k) = x.cross(grads[k]);
  }
  return fields;
}

}  // namespace shellsound
