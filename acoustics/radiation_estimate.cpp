#include "acoustics/radiation_estimate.h"

#include <algorithm>
#include <cmath>
#include <thread>

namespace shellsound::acoustics {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The screen calibration, a power gain in dB at ka (a = the surface's radius about the centre):
//   10 log10(x² / (1 + x²)) + kDriftDbPerKa min(ka, kDriftKaMax) + kOffsetDb,   x = kEdgeScale ka.
// The first term is the edge exchange (a rigid disk's low-ka limit alone would give x = 4 ka/(3π)
// = 0.42 ka); the fit over the default can's 217 modes (55 Hz to 5 kHz, ka 0.13 to 11.7; robust
// least squares in dB, scripts/fallback_calibration.py) gives the constants below, and the drift
// is held beyond the ka it was fitted on.
constexpr double kEdgeScale = 0.2313, kDriftDbPerKa = 0.2894, kDriftKaMax = 12.0, kOffsetDb = 1.672;

// N directions on the unit sphere, evenly spread (the Fibonacci lattice); each weighs 4π/N.
Eigen::Matrix3Xd fibonacci_directions(int n) {
  Eigen::Matrix3Xd d(3, n);
  const double golden = kPi * (1 + std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, s = std::sqrt(std::max(0.0, 1 - z * z)), t = golden * (i + 0.5);
    d.col(i) << s * std::cos(t), s * std::sin(t), z;
  }
  return d;
}

}  // namespace

RadiationEstimate::RadiationEstimate(const ModalModel& model, const Eigen::Vector3d& center,
                                     const RadiationEstimateOptions& options)
    : options_(options), two_sided_(!model.closed), center_(center) {
  const TriMesh& mesh = model.mesh;
  const int nv = mesh.num_vertices(), r = model.num_modes();
  // Vertex area normals: a third of each adjacent triangle's area vector (outward for closed
  // bodies; a screen's orientation cancels in u_n (d·n)).
  Eigen::Matrix3Xd area_normal = Eigen::Matrix3Xd::Zero(3, nv);
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)), b = mesh.vertices.row(mesh.triangles(t, 1)),
                          c = mesh.vertices.row(mesh.triangles(t, 2));
    const Eigen::Vector3d third = (b - a).cross(c - a) / 6.0;
    for (int k = 0; k < 3; ++k) area_normal.col(mesh.triangles(t, k)) += third;
  }
  points_.resize(3, nv);
  normals_.resize(3, nv);
  for (int v = 0; v < nv; ++v) {
    points_.col(v) = mesh.vertices.row(v).transpose() - center;
    radius_ = std::max(radius_, points_.col(v).norm());
    const double area = area_normal.col(v).norm();
    normals_.col(v) = area > 0 ? Eigen::Vector3d(area_normal.col(v) / area) : Eigen::Vector3d::Zero();
  }
  normal_area_.resize(r, nv);
  omega_.resize(r);
  for (int i = 0; i < r; ++i) {
    omega_[i] = std::sqrt(std::max(0.0, model.eigenvalues[i]));
    const RowMatrixX3d& phi = model.shapes[size_t(i)];
    for (int v = 0; v < nv; ++v) normal_area_(i, v) = phi.row(v).dot(area_normal.col(v));
  }
}

double RadiationEstimate::calibration_db(double ka) const {
  if (!two_sided_) return 0;
  const double x = kEdgeScale * ka;
  return 10 * std::log10(x * x / (1 + x * x)) + kDriftDbPerKa * std::min(ka, kDriftKaMax) + kOffsetDb;
}

std::complex<double> RadiationEstimate::raw_far_field(int mode, const Eigen::Vector3d& d) const {
  const double w = omega_[mode], k = w / options_.sound_speed;
  double re = 0, im = 0;
  for (int v = 0; v < int(points_.cols()); ++v) {
    const double dn = d.dot(normals_.col(v));
    const double weight = (two_sided_ ? 2 * dn : 1 + dn) * normal_area_(mode, v);
    const double phase = -k * d.dot(points_.col(v));
    re += weight * std::cos(phase);
    im += weight * std::sin(phase);
  }
  return -options_.air_density * w * w / (4 * kPi) * std::complex<double>(re, im);
}

std::complex<double> RadiationEstimate::far_field(int mode, const Eigen::Vector3d& direction) const {
  const double ka = omega_[mode] / options_.sound_speed * radius_;
  return raw_far_field(mode, direction.normalized()) * std::pow(10.0, calibration_db(ka) / 20);
}

std::complex<double> RadiationEstimate::pressure(int mode, const Eigen::Vector3d& x) const {
  const Eigen::Vector3d y = x - center_;
  const double R = y.norm(), k = omega_[mode] / options_.sound_speed;
  return far_field(mode, y) * std::exp(std::complex<double>(0, k * R)) / R;
}

Eigen::VectorXd RadiationEstimate::radiation_dampings() const {
  const int r = num_modes();
  const Eigen::Matrix3Xd dirs = fibonacci_directions(std::max(1, options_.directions));
  Eigen::VectorXd d_rad = Eigen::VectorXd::Zero(r);
  // Modes are independent: split them over the cores (each result is written by one thread, so
  // the values do not depend on the thread count).
  auto work = [&](int first, int stride) {
    for (int i = first; i < r; i += stride) {
      if (omega_[i] <= 0) continue;
      double sum = 0;
      for (int j = 0; j < int(dirs.cols()); ++j) sum += std::norm(raw_far_field(i, dirs.col(j)));
      const double ka = omega_[i] / options_.sound_speed * radius_;
      const double power = sum * 4 * kPi / double(dirs.cols()) / (2 * options_.air_density * options_.sound_speed);
      d_rad[i] = 2 * power / (omega_[i] * omega_[i]) * std::pow(10.0, calibration_db(ka) / 10);
    }
  };
  const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t, threads);
  work(0, threads);
  for (auto& t : pool) t.join();
  return d_rad;
}

}  // namespace shellsound::acoustics
