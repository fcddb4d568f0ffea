// Pulsating sphere, ka = 5: the project's default transfer against the naive FEM path (issue 3,
// "Performance"). benchmarks/transfer_vs_naive.sh times whole commands; this program gives it the
// pieces the `shellsound` command line does not offer:
//   bench_transfer_vs_naive model OUT.modes.h5 [ka=5]        the sphere's modal model (one mode)
//   bench_transfer_vs_naive naive MODES OUT.ffat.h5 PPW      the whole transfer command (run_transfer,
//                                                            as `shellsound transfer` runs it) with the
//                                                            preset `naive` at PPW points per wavelength,
//                                                            UMFPACK
//   bench_transfer_vs_naive error FFAT.h5 [ka=5]             prints "unknowns error_3a worst_other_radii"
//
// The model: a 5120-triangle geodesic sphere, a = 0.1 m, steel 1 mm, whose one "mode" is the
// pulsating displacement φ = U n̂ at ω = ka·c/a, mass-normalized with the lumped (area) mass,
// φᵀMφ = ρ h 4πa² U² = 1. Its exact field is acoustics/analytic_radiators.h's n = 0 sphere with
// u_n = U' Y_0^0 = U, i.e. U' = sqrt(4π) U.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "acoustics/analytic_radiators.h"
#include "acoustics/ffat_map.h"
#include "acoustics/transfer.h"
#include "common/error.h"
#include "common/log.h"
#include "common/mpi_session.h"
#include "meshes/generators.h"
#include "modal/material.h"
#include "modal/modal_model.h"

using namespace shellsound;
using namespace shellsound::acoustics;

namespace {

constexpr double kRadius = 0.1;

Material shell_material() {
  Material steel = load_material("steel");
  steel.thickness = 1e-3;
  return steel;
}

double displacement_amplitude() {
  const Material m = shell_material();
  return 1 / std::sqrt(m.density * m.thickness * 4 * M_PI * kRadius * kRadius);
}

void write_model(const std::string& path, double ka) {
  ModalModel model;
  model.mesh = make_geodesic_sphere(kRadius, 16);  // 20·16² = 5120 triangles
  model.material = shell_material();
  model.kind = "shell";
  model.closed = true;
  model.rigid_modes_removed = 6;
  const double omega = ka * Medium().sound_speed / kRadius;
  model.eigenvalues = Eigen::VectorXd::Constant(1, omega * omega);
  RowMatrixX3d shape(model.mesh.num_vertices(), 3);
  const double U = displacement_amplitude();
  for (int v = 0; v < shape.rows(); ++v) shape.row(v) = U * model.mesh.vertices.row(v).normalized();
  model.shapes.push_back(shape);
  write_modal_model(model, path);
}

// max over 400 random directions |p_FFAT − p_exact| / max |p_exact| at R (the error).
double map_error(const FfatModeMap& map, double omega, double R) {
  SphereRadiator sphere;
  sphere.n = 0;
  sphere.radius = kRadius;
  sphere.displacement = std::sqrt(4 * M_PI) * displacement_amplitude();
  const Medium medium;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  double err = 0, scale = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const std::complex<double> exact = exact_pressure(sphere, medium, omega, R * d);
    err = std::max(err, std::abs(map.pressure(R * d) - exact));
    scale = std::max(scale, std::abs(exact));
  }
  return err / scale;
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_transfer_vs_naive model OUT.modes.h5 [ka]\n"
               "       bench_transfer_vs_naive naive MODES.h5 OUT.ffat.h5 PPW\n"
               "       bench_transfer_vs_naive error FFAT.h5 [ka]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  if (argc < 3) return usage();
  const std::string what = argv[1];
  try {
    if (what == "model") {
      write_model(argv[2], argc > 3 ? std::atof(argv[3]) : 5.0);
    } else if (what == "naive" && argc == 5) {
      set_log_level("warn");
      TransferOptions o;
      o.preset = transfer_preset("naive");
      o.preset.points_per_wavelength = std::atof(argv[4]);
      o.mesh_path = MeshPath::shells;
      o.solver = LinearSolverKind::umfpack;
      run_transfer(argv[2], argv[3], o);
    } else if (what == "error") {
      const double ka = argc > 3 ? std::atof(argv[3]) : 5.0;
      const double omega = ka * Medium().sound_speed / kRadius;
      const FfatMaps maps = read_ffat_file(argv[2]);
      const FfatModeMap& map = maps.modes.at(0);
      double other = 0;
      for (double R : {map.radii.front(), 5 * kRadius, 10 * kRadius}) other = std::max(other, map_error(map, omega, R));
      std::printf("%lld %.3e %.3e\n", map.unknowns, map_error(map, omega, 3 * kRadius), other);
    } else {
      return usage();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_transfer_vs_naive: %s\n", e.what());
    return 1;
  }
  return 0;
}
