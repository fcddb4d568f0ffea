#include "validation/sphere_transfer.h"
#include "validation/error_time_plot.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "acoustics/analytic_radiators.h"
#include "acoustics/spherical_functions.h"
#include "acoustics/surface_field.h"
#include "common/error.h"
#include "common/log.h"
#include "meshes/generators.h"

namespace shellsound {

using namespace acoustics;
using cplx = std::complex<double>;

SphereTransferResult run_sphere_transfer_case(const SphereTransferCase& c, LinearSolverKind solver) {
  SphereTransferResult res;
  res.c = c;
  const double a = 0.1;
  Medium medium;
  const double k = c.ka / a, omega = k * medium.sound_speed;
  SphereRadiator sphere;
  sphere.n = c.n;
  sphere.m = c.m;
  sphere.radius = a;
  sphere.displacement = 1e-6;

  // The sphere as an ordinary triangle mesh (generic path), or as the shells path's exact sphere.
  const int level = std::max(1, int(std::lround(std::sqrt(c.surface_triangles / 20.0))));
  TriMesh mesh = make_geodesic_sphere(a, level);
  Radiator radiator = make_radiator(mesh);
  radiator.center.setZero();
  radiator.bounding_radius = a;
  TransferOptions options;
  options.preset = transfer_preset(c.preset);
  options.mesh_path = c.path;
  options.solver = solver;
  options.medium = medium;
  options.terms = c.terms;

  NeumannData g;
  RowMatrixX3d displacement(mesh.num_vertices(), 3);
  std::unique_ptr<SurfaceLocator> locator;
  if (c.path == MeshPath::shells) {
    radiator.sphere_radius = a;
    // ∂p/∂n = ρω² u_n with the exact u_n = U Y_n^m on the exact sphere.
    g = [=](const Eigen::Vector3d& x, const Eigen::Vector3d&) {
      return cplx(medium.air_density * omega * omega * normal_displacement(sphere, a * x.normalized()));
    };
  } else {
    // A modal-model-like field: vertex displacements U Y_n^m n̂, linear on each triangle.
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const Eigen::Vector3d n = mesh.vertices.row(v).normalized();
      displacement.row(v) = normal_displacement(sphere, a * n) * n.transpose();
    }
    locator = std::make_unique<SurfaceLocator>(mesh);
    const SurfaceLocator* loc = locator.get();
    g = [=, &displacement](const Eigen::Vector3d& x, const Eigen::Vector3d&) {
      return cplx(medium.air_density * omega * omega * loc->normal_component(displacement, x));
    };
  }
  const ModeTransfer t = transfer_one(radiator, omega, g, options, c.n);
  const FfatModeMap& map = t.map;

  // Errors over a fixed set of random directions.
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> dirs(400);
  for (auto& d : dirs) d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  auto error_at = [&](double R) {
    double err = 0, scale = 0;
    for (const auto& d : dirs) {
      const cplx exact = exact_pressure(sphere, medium, omega, R * d);
      err = std::max(err, std::abs(map.pressure(R * d) - exact));
      scale = std::max(scale, std::abs(exact));
    }
    return err / scale;
  };
  res.error_inner = error_at(map.radii.front());
  res.error_3a = error_at(3 * a);
  res.error_5a = error_at(5 * a);
  res.error_10a = error_at(10 * a);
  double err = 0, scale = 0;
  for (const auto& d : dirs) {
    const auto [theta, phi] = direction_angles(d);
    const cplx exact = exact_psi(sphere, medium, omega, 1, theta, phi);
    err = std::max(err, std::abs(map.psi_at(1, theta, phi) - exact));
    scale = std::max(scale, std::abs(exact));
  }
  res.error_far = err / scale;
  if (c.n == 1 && c.m == 0 && map.terms() >= 2)
    res.psi2_over_psi1_error = std::abs(map.psi_at(2, 0.0, 0.0) / map.psi_at(1, 0.0, 0.0) - cplx(0, 1));
  res.extra_term = t.extra_term;
  res.radiation_damping_error =
      (2 * t.radiated_power / (omega * omega)) / exact_radiation_damping(sphere, medium, omega) - 1;
  res.fit_condition = map.fit_condition;
  res.fit_residual = map.fit_residual;
  res.angular_error = t.angular_error;
  res.terms = map.terms();
  res.ntheta = int(map.theta.size());
  res.nphi = int(map.phi.size());
  res.unknowns = t.stats.unknowns;
  res.seconds = t.seconds;
  res.factor_seconds = t.stats.factor_seconds;
  res.factor_bytes = t.stats.factor_bytes;
  return res;
}

std::vector<SphereTransferResult> run_sphere_study(const SphereStudyOptions& o) {
  std::vector<SphereTransferResult> out;
  for (const auto& path : o.paths)
    for (const auto& preset : o.presets)
      for (const auto& [n, m] : o.orders)
        for (double ka : o.ka) {
          SphereTransferCase c;
          c.n = n;
          c.m = m;
          c.ka = ka;
          c.preset = preset;
          c.path = path;
          c.surface_triangles = o.generic_sphere_triangles;
          c.terms = o.extra_term ? n + 2 : 0;
          try {
            out.push_back(run_sphere_transfer_case(c));
            const auto& r = out.back();
            spdlog::info("{} {} n={} m={} ka={:.3g}: err 3a {:.2e}, far {:.2e}, d_rad {:+.2e}, {} unknowns, {:.1f} s",
                         to_string(path), preset, n, m, ka, r.error_3a, r.error_far, r.radiation_damping_error,
                         r.unknowns, r.seconds);
          } catch (const InputError& e) {
            // A refusal (e.g. not enough memory) is a result: reported, not hidden.
            SphereTransferResult r;
            r.c = c;
            r.error_3a = r.error_far = NAN;
            out.push_back(r);
            spdlog::warn("{} {} n={} ka={:.3g}: refused: {}", to_string(path), preset, n, ka, e.problem());
          }
        }
  return out;
}

std::string sphere_study_csv(const std::vector<SphereTransferResult>& results) {
  std::ostringstream s;
  s << "path,preset,n,m,ka,error_inner,error_3a,error_5a,error_10a,error_far,psi2_over_psi1_error,extra_term,"
       "radiation_damping_error,terms,ntheta,nphi,fit_residual,fit_condition,angular_error,unknowns,seconds,"
       "factor_seconds,factor_bytes\n";
  s.precision(6);
  for (const auto& r : results)
    s << to_string(r.c.path) << ',' << r.c.preset << ',' << r.c.n << ',' << r.c.m << ',' << r.c.ka << ','
      << r.error_inner << ',' << r.error_3a << ',' << r.error_5a << ',' << r.error_10a << ',' << r.error_far << ','
      << r.psi2_over_psi1_error << ',' << r.extra_term << ',' << r.radiation_damping_error << ',' << r.terms << ','
      << r.ntheta << ',' << r.nphi << ',' << r.fit_residual << ',' << r.fit_condition << ',' << r.angular_error
      << ',' << r.unknowns << ',' << r.seconds << ',' << r.factor_seconds << ',' << r.factor_bytes << '\n';
  return s.str();
}

std::string sphere_study_markdown(const std::vector<SphereTransferResult>& results) {
  std::ostringstream s;
  s << "# Acoustic transfer against the exact radiating spheres\n\n"
       "Sphere a = 0.1 m, surface displacement U·Y_n^m, air c = 343 m/s, ρ = 1.225 kg/m³. Error of a map: "
       "max over 400 random directions |p_FFAT − p_exact| / max |p_exact| (complex p) at R; far field: Ψ1 "
       "against docs/theory.md §2.3. d_rad: radiation damping 2W/ω² against the exact radiated power.\n\n"
       "M-th term: the last term's largest contribution at the sample radii, relative to max |p|.\n\n"
       "| path | preset | n | m | ka | R_inner | 3a | 5a | 10a | far | d_rad | M | M-th term | grid | fit res. | "
       "cond | unknowns | time (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const auto& r : results) {
    std::snprintf(line, sizeof line,
                  "| %s | %s | %d | %d | %.3g | %.1e | %.1e | %.1e | %.1e | %.1e | %+.1e | %d | %.1e | %dx%d | %.0e | "
                  "%.0f | %lld | %.1f |\n",
                  to_string(r.c.path), r.c.preset.c_str(), r.c.n, r.c.m, r.c.ka, r.error_inner, r.error_3a,
                  r.error_5a, r.error_10a, r.error_far, r.radiation_damping_error, r.terms, r.extra_term, r.ntheta, r.nphi,
                  r.fit_residual, r.fit_condition, r.unknowns, r.seconds);
    s << line;
  }
  return s.str();
}

std::vector<std::string> write_sphere_study_plots(const std::vector<SphereTransferResult>& results,
                                                  const std::string& dir) {
  std::vector<std::string> written;
  for (MeshPath path : {MeshPath::shells, MeshPath::generic}) {
    ErrorTimePlot plot;
    plot.title = std::string("Exact spheres, ") + to_string(path) + " path: error against time";
    plot.y_label = "worst error (R_inner, 3a, 5a, 10a, far field)";
    plot.marker_names = {"n = 0", "n = 1", "n = 2", "n = 3"};
    plot.target = 1e-2;
    for (const auto& r : results) {
      if (r.c.path != path) continue;
      ErrorTimePoint p;
      p.seconds = r.seconds;
      p.error = std::max({r.error_inner, r.error_3a, r.error_5a, r.error_10a, r.error_far});
      p.series = r.c.preset;
      p.marker = r.c.n;
      plot.points.push_back(p);
    }
    if (plot.points.empty()) continue;
    const std::string file = dir + "/error_vs_time_" + to_string(path) + ".png";
    write_error_time_png(plot, file);
    written.push_back(file);
  }
  return written;
}

}  // namespace shellsound
