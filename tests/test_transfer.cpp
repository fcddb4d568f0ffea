// Acoustic transfer (FEM + PML, FFAT) against the exact radiating spheres, the hard cases, the
// solvers' agreement, and the transfer command's file handling (resume, refusals).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

#include <unistd.h>  // environ

#include "acoustics/complex_symmetric_solver.h"
#include "acoustics/ffat_map.h"
#include "acoustics/open_shell_surrogate.h"
#include "acoustics/spherical_functions.h"
#include "acoustics/transfer.h"
#include "acoustics/transfer_cost.h"
#include "common/error.h"
#include "common/h5.h"
#include "meshes/generators.h"
#include "modal/modal_model.h"
#include "modal/shell_modes.h"
#include "validation/sphere_transfer.h"

using namespace shellsound;
using namespace shellsound::acoustics;
namespace fs = std::filesystem;

namespace {

SphereTransferResult run(int n, int m, double ka, const std::string& preset = "standard", int terms = 0,
                         LinearSolverKind solver = LinearSolverKind::zmumps) {
  SphereTransferCase c;
  c.n = n;
  c.m = m;
  c.ka = ka;
  c.preset = preset;
  c.terms = terms;
  return run_sphere_transfer_case(c, solver);
}

void expect_map_error_below(const SphereTransferResult& r, double tol) {
  SCOPED_TRACE("n=" + std::to_string(r.c.n) + " ka=" + std::to_string(r.c.ka) + " " + r.c.preset);
  EXPECT_LE(r.error_inner, tol);
  EXPECT_LE(r.error_3a, tol);
  EXPECT_LE(r.error_5a, tol);
  EXPECT_LE(r.error_10a, tol);
  EXPECT_LE(r.error_far, tol);
}

// A "solver" whose solution is a known sum of outgoing waves, p = Σ c_nm h_n(kr) Y_nm, so that
// OutgoingExpansion can be checked without a FEM solve.
class KnownOutgoingField : public HelmholtzPmlSolver {
 public:
  // Every degree of about the same size on the sphere of radius r_equal.
  KnownOutgoingField(double k, int n_max, double r_equal) : k_(k), n_max_(n_max) {
    std::mt19937 rng(5);
    std::normal_distribution<double> normal;
    const std::vector<std::complex<double>> h = spherical_hankel1_upto(n_max, k * r_equal);
    for (int n = 0; n <= n_max; ++n)
      for (int m = -n; m <= n; ++m) c_.push_back(std::complex<double>(normal(rng), normal(rng)) / std::abs(h[size_t(n)]));
  }
  std::complex<double> exact(const Eigen::Vector3d& x) const {
    const auto [theta, phi] = direction_angles(x);
    const std::vector<std::complex<double>> h = spherical_hankel1_upto(n_max_, k_ * x.norm());
    std::complex<double> p = 0;
    for (int n = 0, q = 0; n <= n_max_; ++n)
      for (int m = -n; m <= n; ++m, ++q) p += c_[size_t(q)] * h[size_t(n)] * real_spherical_harmonic(n, m, theta, phi);
    return p;
  }
  std::vector<std::complex<double>> pressure(int, const std::vector<Eigen::Vector3d>& points) const override {
    std::vector<std::complex<double>> p;
    for (const auto& x : points) p.push_back(exact(x));
    return p;
  }
  long long unknowns() const override { return 0; }
  double estimate_factor_bytes() override { return 0; }
  void factorize(double, double) override {}
  void solve(const std::vector<NeumannData>&) override {}
  std::vector<int> solve_near(const std::vector<double>& ks, const std::vector<NeumannData>&, double, int) override {
    return std::vector<int>(ks.size(), 1);
  }
  double solve_near_bytes_per_datum(int) const override { return 0; }
  double radiated_power(int, double, double) const override { return 0; }
  void write_vtu(int, const std::string&) const override {}
  const HelmholtzStats& stats() const override { return stats_; }

 private:
  double k_;
  int n_max_;
  std::vector<std::complex<double>> c_;
  HelmholtzStats stats_;
};

}  // namespace

// The expansion recovers a field of degree 20 from its samples on R_s, and evaluates it the same
// at scattered directions and, separably, on a tensor grid (as the maps sample it).
long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * ::sysconf(_SC_PAGESIZE);
}

// The memory check before a factorization counts the heap this process has freed (an earlier
// band's mesh and factors) as available: 256 MB freed in small blocks below a live one stay
// resident until available_memory_bytes() hands them back.
TEST(AvailableMemory, HandsThisProcesssFreedHeapBackFirst) {
  std::vector<char*> blocks;
  for (int i = 0; i < 4096; ++i) {
    blocks.push_back(static_cast<char*>(std::malloc(64 << 10)));
    std::memset(blocks.back(), 1, 64 << 10);
  }
  char* pin = static_cast<char*>(std::malloc(64));  // keeps the freed blocks below the heap's top
  for (char* b : blocks) std::free(b);
  const long before = resident_bytes();
  EXPECT_GT(available_memory_bytes(), 0.0);
  const long after = resident_bytes();
  std::free(pin);
  EXPECT_GT(before - after, 200L << 20) << "resident " << before / 1e6 << " MB -> " << after / 1e6 << " MB";
}

// Degrees above the one the mesh resolves are dropped whatever their size (here every degree
// is about as large as the others at R_s).
TEST(OutgoingExpansionOfAKnownField, DropsTheDegreesAboveTheResolvedOne) {
  const double k = 4.0;
  const KnownOutgoingField field(k, 20, 1.2);
  const OutgoingExpansion expansion(field, 0, Eigen::Vector3d::Zero(), 1.2, k, 24, 1e-12, 12);
  EXPECT_EQ(expansion.highest_degree(), 12);
  EXPECT_EQ(expansion.share_from_degree(13, 1.3), 0.0);
  EXPECT_GT(expansion.share_from_degree(12, 1.3), 0.1);
}

TEST(OutgoingExpansionOfAKnownField, ScatteredAndTensorGridEvaluationsAgreeWithTheField) {
  const double k = 4.0;
  const KnownOutgoingField field(k, 20, 1.2);
  const OutgoingExpansion expansion(field, 0, Eigen::Vector3d::Zero(), 1.2, k, 24, 1e-12, 24);
  EXPECT_EQ(expansion.highest_degree(), 20);
  const std::vector<double> radii{1.3, 2.0, 5.0};
  const std::vector<double> theta = ffat_theta_grid(13), phi = ffat_phi_grid(24);
  const std::vector<Eigen::Vector3d> directions = ffat_grid_directions(13, 24);
  const Eigen::MatrixXcd grid = expansion.pressure_on_grid(radii, theta, phi);
  const Eigen::MatrixXcd scattered = expansion.pressure(radii, directions);
  ASSERT_EQ(grid.rows(), 3);
  ASSERT_EQ(grid.cols(), Eigen::Index(directions.size()));
  for (size_t i = 0; i < radii.size(); ++i) {
    double scale = 0, to_field = 0, between = 0;
    for (size_t d = 0; d < directions.size(); ++d) {
      const std::complex<double> want = field.exact(radii[i] * directions[d]);
      scale = std::max(scale, std::abs(want));
      to_field = std::max(to_field, std::abs(grid(Eigen::Index(i), Eigen::Index(d)) - want));
      between = std::max(between, std::abs(grid(Eigen::Index(i), Eigen::Index(d)) - scattered(Eigen::Index(i), Eigen::Index(d))));
    }
    std::printf("R = %.1f: %.1e from the field, %.1e between the two evaluations (relative)\n", radii[i],
                to_field / scale, between / scale);
    EXPECT_LT(to_field, 1e-10 * scale) << "R = " << radii[i];
    EXPECT_LT(between, 1e-12 * scale) << "R = " << radii[i];
  }
}

// Standard preset, shells path: <= 1 % for ka <= 5 at every radius and in the far field, and the
// radiation damping within 1 % of the exact radiated power (docs/theory.md §1.2).
TEST(TransferShells, PulsatingSphereStandard) {
  for (double ka : {0.1, 0.5, 1.0, M_PI, 5.0}) {
    const auto r = run(0, 0, ka);
    expect_map_error_below(r, 1e-2);
    EXPECT_LE(std::abs(r.radiation_damping_error), 1e-2) << "ka " << ka;
    EXPECT_LE(r.fit_condition, 1e3) << "ka " << ka;
  }
}

// Oscillating sphere with M = n + 2 = 3 terms: Ψ2/Ψ1 = i within 1 %, the extra term's
// contribution at the sample radii <= 1e-2 (docs/theory.md §2.3), radiation damping within 1 %.
TEST(TransferShells, OscillatingSphereExtraTermAndPsiRatio) {
  for (double ka : {0.5, 1.0, 5.0}) {
    const auto r = run(1, 0, ka, "standard", 3);
    expect_map_error_below(r, 1e-2);
    EXPECT_LE(r.psi2_over_psi1_error, 1e-2) << "ka " << ka;
    EXPECT_LE(r.extra_term, 1e-2) << "ka " << ka;
    EXPECT_LE(std::abs(r.radiation_damping_error), 1e-2) << "ka " << ka;
  }
}

TEST(TransferShells, OrderTwoAndThreeSpheres) {
  expect_map_error_below(run(2, 1, 1.0), 1e-2);
  expect_map_error_below(run(2, 1, 5.0), 1e-2);
  expect_map_error_below(run(3, 2, 1.0), 1e-2);
}

// A degree-6 field needs 7 terms near the sphere (h_6 = h_0 Σ_{j≤6} b_j x^{-j}): the transfer
// takes them from its expansion's highest degree. With the preset's cap of 4 terms the innermost
// radius could not be held.
TEST(TransferShells, OrderSixSphereGetsTheTermsItsNearFieldNeeds) {
  const auto r = run(6, 3, 1.0);
  std::printf("n = 6, ka = 1: M = %d, inner %.2e, far %.2e, fit residual %.1e\n", r.terms, r.error_inner, r.error_far,
              r.fit_residual);
  EXPECT_GE(r.terms, 7);
  expect_map_error_below(r, 1e-2);
}

// M = n + 2 for the order-2 sphere: the extra term stays at noise level (measured 6.4e-15 at
// ka = 1; 1.2e-14 at ka = 10, 5.6e-2 before the expansion dropped the degrees the cube sphere
// does not resolve).
TEST(TransferShells, OrderTwoExtraTerm) {
  for (double ka : {1.0, 10.0}) {
    const auto r = run(2, 1, ka, "standard", 4);
    expect_map_error_below(r, 1e-2);
    EXPECT_LE(r.extra_term, 1e-2) << "ka " << ka;
  }
}

// n = 3 with M = n + 2 = 5, standard preset. Before the expansion dropped the degrees finer than
// the cube sphere resolves, the fifth term held the mesh's error waves (degrees 17–21, 2.5e-3
// of the field at R_s, at ka = π): 1.4e-2 of |p| at ka = π, 0.12 at ka = 10, and at ka = 0.1 a
// far-field error of 0.86. Measured now: 2.0e-3 (ka = 0.1), 5.2e-14 (π), 7.6e-14 (10), map
// errors 3.2e-3, 1.8e-3, 3.6e-3.
TEST(TransferShells, OrderThreeExtraTermStandard) {
  for (double ka : {0.1, M_PI, 10.0}) {
    const auto r = run(3, 2, ka, "standard", 5);
    expect_map_error_below(r, 1e-2);
    EXPECT_LE(r.extra_term, 1e-2) << "ka " << ka;
  }
}

// The same on the reference preset: the fifth term comes out at round-off (measured 4.6e-14,
// 5.3e-14 on 2026-12-21).
TEST(TransferShells, OrderThreeExtraTerm) {
  const auto r = run(3, 2, M_PI, "reference", 5);
  std::printf("n = 3, ka = pi, M = 5: extra term %.2e, far-field error %.2e\n", r.extra_term, r.error_far);
  expect_map_error_below(r, 1e-2);
  EXPECT_LE(r.extra_term, 1e-2);
}

// Hard case: ka = 0.1 with a PML (0.5 a thick) about 1/120 of the wavelength: accurate, and a
// fit condition <= 1e3.
TEST(TransferShells, LowKaThinPml) {
  const auto r = run(1, 0, 0.1);
  expect_map_error_below(r, 1e-2);
  EXPECT_LE(r.fit_condition, 1e3);
}

// Hard case: ka = 10 (pollution). Refinement must converge: draft -> standard -> reference
// errors fall, standard within 3 %.
TEST(TransferShells, HighKaRefinementConverges) {
  const auto draft = run(1, 0, 10.0, "draft"), standard = run(1, 0, 10.0, "standard");
  EXPECT_LE(standard.error_3a, 3e-2);
  EXPECT_LE(standard.error_far, 3e-2);
  EXPECT_LT(standard.error_3a, 0.5 * draft.error_3a);
}

// Hard case: ka = π, where the interior Dirichlet problem of the sphere resonates (j_0(ka) = 0):
// the exterior FEM problem has no interior, so nothing may degrade.
TEST(TransferShells, InteriorResonanceKaPi) { expect_map_error_below(run(0, 0, M_PI), 1e-2); }

// Generic path: gmsh tetrahedra around the sphere as a 5120-triangle mesh, Neumann data from a
// vertex field as from a modal model; the map within `tol` at every radius, d_rad within 1 %.
namespace {
void expect_generic_sphere_within(int n, double ka, double tol) {
  SphereTransferCase c;
  c.n = n;
  c.ka = ka;
  c.path = MeshPath::generic;
  const auto r = run_sphere_transfer_case(c);
  expect_map_error_below(r, tol);
  EXPECT_LE(std::abs(r.radiation_damping_error), 1e-2);
}
}  // namespace

// At low ka, where a PML of uniform tetrahedral layers must be a quarter wavelength thick: the
// oscillating sphere within 1 %.
TEST(TransferGeneric, OscillatingSphereLowKa) { expect_generic_sphere_within(1, 0.3, 1e-2); }

// At ka = 10 (the 5 % there), where the PML is capped at half a wavelength (0.5a would be
// 0.8 λ): measured 1.3e-2 at every radius on this 5,120-triangle sphere (docs/validation.md,
// "Exact radiating spheres, generic path"), d_rad −0.78 %; about 50 s.
TEST(TransferGeneric, OscillatingSphereHighKaWithHalfWavelengthPml) { expect_generic_sphere_within(1, 10, 5e-2); }

// A frequency band: the oscillating sphere (shells path, standard) at ka = 2 and 2.06 on one
// mesh. The higher frequency is solved by GMRES on the lower's factorization: its map is within the preset's 1 % of the exact field at 3a, its
// radiation damping within 1 %, and it equals, to 1e-9, the map of a direct factorization at its
// own frequency on the same mesh (band_max_iterations = 0).
// Nearby frequencies of a band are solved by GMRES on its factorization, three of them in
// lockstep (one multi-right-hand-side solve per iteration), each to the direct solve's maps.
TEST(TransferBand, NearbyFrequencyIsSolvedByGmresOnTheBandsFactorization) {
  const double a = 0.1;
  Medium medium;
  SphereRadiator sphere;
  sphere.n = 1;
  sphere.m = 0;
  sphere.radius = a;
  Radiator radiator = make_radiator(make_geodesic_sphere(a, 8));
  radiator.center.setZero();
  radiator.bounding_radius = radiator.sphere_radius = a;
  TransferBand band;
  for (const double ka : {2.0, 2.06, 1.97, 2.03}) {
    const double omega = ka / a * medium.sound_speed;
    band.omegas.push_back(omega);
    band.data.push_back([=](const Eigen::Vector3d& x, const Eigen::Vector3d&) {
      return std::complex<double>(medium.air_density * omega * omega * normal_displacement(sphere, a * x.normalized()));
    });
  }
  TransferOptions options;
  options.medium = medium;
  options.mesh_path = MeshPath::shells;
  const std::vector<ModeTransfer> near = transfer_band(radiator, band, options, 1);
  options.preset.band_max_iterations = 0;
  const std::vector<ModeTransfer> direct = transfer_band(radiator, band, options, 1);
  ASSERT_EQ(near.size(), 4u);
  // The factorization is made at the frequency nearest the band's geometric middle (ka 2.0145):
  // ka = 2. The others are solved near it.
  const size_t factored = 0;
  EXPECT_EQ(near[factored].stats.iterations, 0);
  for (const size_t iterated : {1, 2, 3}) {
    EXPECT_GT(near[iterated].stats.iterations, 0);
    EXPECT_LE(near[iterated].stats.iterations, 40);
    EXPECT_NEAR(near[iterated].factored_at_hz, band.omegas[factored] / (2 * M_PI), 1e-9);
    EXPECT_EQ(direct[iterated].stats.iterations, 0);
    EXPECT_EQ(near[iterated].stats.unknowns, direct[iterated].stats.unknowns);
  }
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (size_t f = 0; f < 4; ++f) {
    const double omega = band.omegas[f];
    double err = 0, diff = 0, scale = 0;
    for (int d = 0; d < 200; ++d) {
      const Eigen::Vector3d x = 3 * a * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const std::complex<double> exact = exact_pressure(sphere, medium, omega, x);
      err = std::max(err, std::abs(near[f].map.pressure(x) - exact));
      diff = std::max(diff, std::abs(near[f].map.pressure(x) - direct[f].map.pressure(x)));
      scale = std::max(scale, std::abs(exact));
    }
    const double damping = 2 * near[f].radiated_power / (omega * omega);
    std::printf("band, ka %.2f: %d GMRES iterations, error at 3a %.2e, against the direct solve %.1e, d_rad/exact - 1 "
                "%.1e\n",
                omega * a / medium.sound_speed, near[f].stats.iterations, err / scale, diff / scale,
                damping / exact_radiation_damping(sphere, medium, omega) - 1);
    EXPECT_LE(err / scale, 1e-2);
    EXPECT_LE(diff / scale, 1e-9);
    EXPECT_NEAR(damping / exact_radiation_damping(sphere, medium, omega), 1.0, 1e-2);
  }
}

// ZMUMPS (LDL^T, sym = 2) and UMFPACK (LU) solve the same complex symmetric system.
TEST(TransferShells, ZmumpsAndUmfpackAgree) {
  const auto a = run(2, 1, 2.0, "draft", 0, LinearSolverKind::zmumps);
  const auto b = run(2, 1, 2.0, "draft", 0, LinearSolverKind::umfpack);
  EXPECT_NEAR(a.error_3a, b.error_3a, 1e-8);
  EXPECT_NEAR(a.radiation_damping_error, b.radiation_damping_error, 1e-8);
  EXPECT_EQ(a.unknowns, b.unknowns);
}

// ---- the transfer command's files ----

// This process started MPI isolated (gtest_mpi_main.cpp), which sets OMPI_ and PMIX_ variables
// that a child mpirun would inherit and obey (a singleton, the self transport only): the child
// runs without them.
std::string without_mpi_environment() {
  std::string prefix = "env";
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e), name = entry.substr(0, entry.find('='));
    if (name.rfind("OMPI_", 0) == 0 || name.rfind("PMIX_", 0) == 0) prefix += " -u " + name;
  }
  return prefix + " ";
}

// Every mode's Ψ_j equal to 1e-12 relative (the resume and MPI requirement: the datasets of an
// uninterrupted serial run), and the radiation dampings to `damping_tolerance` relative (0: to
// the last bits, EXPECT_DOUBLE_EQ).
void expect_same_datasets(const FfatMaps& a, const FfatMaps& b, double damping_tolerance) {
  ASSERT_EQ(a.modes.size(), b.modes.size());
  for (size_t i = 0; i < a.modes.size(); ++i) {
    ASSERT_EQ(a.modes[i].terms(), b.modes[i].terms()) << "mode " << i;
    for (int j = 0; j < a.modes[i].terms(); ++j)
      EXPECT_LE((a.modes[i].psi[size_t(j)] - b.modes[i].psi[size_t(j)]).norm(), 1e-12 * a.modes[i].psi[size_t(j)].norm())
          << "mode " << i << " term " << j;
    if (damping_tolerance == 0)
      EXPECT_DOUBLE_EQ(a.radiation_damping[i], b.radiation_damping[i]) << "mode " << i;
    else
      EXPECT_NEAR(a.radiation_damping[i], b.radiation_damping[i], damping_tolerance * a.radiation_damping[i])
          << "mode " << i;
  }
}

class TransferFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shellsound_transfer_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // A closed ABS sphere shell (R 0.1 m, h 1 mm, icosphere): 6 elastic modes, the degenerate
    // n = 2 quintuplet at 1.71 kHz (one frequency group, one factorization) and one mode at
    // 2.04 kHz. The shells path applies.
    const TriMesh mesh = make_icosphere(0.1, 3);
    Material steel = load_material("abs");
    steel.thickness = 1e-3;
    ShellModesOptions o;
    o.solve.num_modes = 6;
    model_ = compute_shell_modes(mesh, steel, true, o);
    modes_ = (dir_ / "sphere.modes.h5").string();
    write_modal_model(model_, modes_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  TransferOptions draft() const {
    TransferOptions o;
    o.preset = transfer_preset("draft");
    return o;
  }
  fs::path dir_;
  ModalModel model_;
  std::string modes_;
};

TEST_F(TransferFiles, WritesMapsThatReadBackResumeFromTheSidecarAndSplitOverMpiRanks) {
  const std::string out = (dir_ / "sphere.ffat.h5").string();
  run_transfer(modes_, out, draft());
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));  // removed on success
  const FfatMaps maps = read_ffat_file(out);
  ASSERT_EQ(int(maps.modes.size()), model_.num_modes());
  for (int i = 0; i < model_.num_modes(); ++i) {
    EXPECT_NEAR(maps.modes[size_t(i)].frequency_hz, model_.frequency_hz(i), 1e-9 * model_.frequency_hz(i));
    EXPECT_GT(maps.radiation_damping[size_t(i)], 0);
    const std::complex<double> p = maps.modes[size_t(i)].pressure(Eigen::Vector3d(0.3, 0.2, 0.1));
    EXPECT_TRUE(std::isfinite(std::abs(p)));
  }
  // A run stopped after the first frequency group (as if killed) leaves no output, only the
  // sidecar; the rerun reuses those 5 modes and writes the same datasets as the uninterrupted run.
  // (Runs stop between air meshes: here each band gets its own, as on two ranks below.)
  const std::string out2 = (dir_ / "again.ffat.h5").string();
  TransferOptions o = draft();
  o.preset.mesh_band_ratio = 1;
  const FfatMaps maps_by_band = [&] {
    const std::string by_band = (dir_ / "by_band.ffat.h5").string();
    run_transfer(modes_, by_band, o);
    return read_ffat_file(by_band);
  }();
  o.stop_after = 1;
  run_transfer(modes_, out2, o);
  EXPECT_FALSE(fs::exists(out2));
  EXPECT_TRUE(fs::exists(out2 + ".partial/mode_00000.h5"));
  o.stop_after = 0;
  TransferReport report;
  run_transfer(modes_, out2, o, &report);
  EXPECT_EQ(report.reused, 5);
  EXPECT_EQ(report.solved, model_.num_modes() - 5);
  const FfatMaps b = read_ffat_file(out2);
  ASSERT_EQ(maps.modes.size(), b.modes.size());
  expect_same_datasets(maps_by_band, b, 0);  // the same computation, resumed

  // Scale-out (here, to share the serial run): `mpirun -np 2 shellsound transfer` gives rank 1
  // the second band's mesh and writes the serial run's datasets (1e-12 relative).
  const std::string parallel = (dir_ / "mpi.ffat.h5").string(), log = (dir_ / "mpi.log").string();
  const std::string command = without_mpi_environment() +
                              "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np 2 --oversubscribe " +
                              std::string(SHELLSOUND_BINARY) + " transfer " + modes_ + " -o " + parallel +
                              " --preset draft --mesh-band-ratio 1 > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  std::stringstream text;
  text << std::ifstream(log).rdbuf();
  ASSERT_EQ(WEXITSTATUS(status), 0) << text.str();
  // Rank 0 solves the quintuplet (modes 0-4), so the line of mode 5 is rank 1's.
  EXPECT_NE(text.str().find("rank 0 of 2 solves meshes 0, 2, ... (5 modes)"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("rank 1 of 2 solves meshes 1, 3, ... (1 modes)"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("mode 5 ("), std::string::npos) << text.str();
  const FfatMaps c = read_ffat_file(parallel);
  ASSERT_EQ(maps.modes.size(), c.modes.size());
  EXPECT_EQ(c.provenance.at("mpi_ranks"), "2");
  expect_same_datasets(maps_by_band, c, 1e-12);
}

// --modes: only the chosen mode's group is solved and the output waits for the rest; a rerun
// without it reuses that mode. An index outside the model is refused before anything is solved.
// The two bands share one air mesh (1.71 and 2.04 kHz, within the default ratio 1.3), sized for
// both whichever is chosen: the finished file holds the datasets of one run of every mode.
TEST_F(TransferFiles, ChosenModesAreSolvedAloneAndTheOutputWaitsForTheRest) {
  const std::string out = (dir_ / "chosen.ffat.h5").string();
  TransferOptions o = draft();
  const int last = model_.num_modes() - 1;  // the 2.04 kHz mode, a group of its own
  o.only_modes = {last};
  TransferReport report;
  run_transfer(modes_, out, o, &report);
  EXPECT_EQ(report.solved, 1);
  EXPECT_FALSE(report.complete);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(out + ".partial/mode_0000" + std::to_string(last) + ".h5"));
  EXPECT_FALSE(fs::exists(out + ".partial/mode_00000.h5"));
  o.only_modes = {model_.num_modes()};
  EXPECT_THROW(run_transfer(modes_, out, o), InputError);
  o.only_modes.clear();
  run_transfer(modes_, out, o, &report);
  EXPECT_EQ(report.reused, 1);
  EXPECT_EQ(report.solved, model_.num_modes() - 1);
  EXPECT_TRUE(report.complete);
  const FfatMaps pieced = read_ffat_file(out);
  EXPECT_EQ(int(pieced.modes.size()), model_.num_modes());
  const std::string whole = (dir_ / "whole.ffat.h5").string();
  run_transfer(modes_, whole, draft());
  expect_same_datasets(read_ffat_file(whole), pieced, 1e-12);
}

// The cost model lays the modes out as the run does (the quintuplet's band and the 2.04 kHz
// band on one air mesh), and `transfer --dry-run` prints a row per band and, last, the total:
// nothing is solved and no file is written.
TEST_F(TransferFiles, DryRunPrintsEachBandsCostAndTheTotalAndWritesNothing) {
  const TransferCost cost = estimate_transfer_cost(model_, TransferOptions());
  ASSERT_EQ(cost.meshes.size(), 1u);
  ASSERT_EQ(cost.meshes[0].bands.size(), 2u);
  EXPECT_EQ(cost.meshes[0].bands[0].modes, 5);
  EXPECT_EQ(cost.meshes[0].bands[1].modes, 1);
  EXPECT_EQ(cost.modes, model_.num_modes());
  EXPECT_GT(cost.meshes[0].unknowns, 1000);
  EXPECT_GT(cost.seconds, 0);
  EXPECT_GT(cost.peak_bytes, 0);
  const std::string out = (dir_ / "dry.ffat.h5").string(), log = (dir_ / "dry.log").string();
  const std::string command = without_mpi_environment() + std::string(SHELLSOUND_BINARY) + " transfer " + modes_ +
                              " -o " + out + " --dry-run > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  std::stringstream text;
  text << std::ifstream(log).rdbuf();
  ASSERT_EQ(WEXITSTATUS(status), 0) << text.str();
  std::vector<std::string> lines;
  for (std::string line; std::getline(text, line);) lines.push_back(line);
  ASSERT_FALSE(lines.empty());
  EXPECT_TRUE(std::regex_match(lines.back(), std::regex("total: [0-9]+ s, peak [0-9.]+ GB"))) << lines.back();
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
}

TEST_F(TransferFiles, SidecarOfAnotherModelIsRefused) {
  const std::string out = (dir_ / "x.ffat.h5").string();
  fs::create_directories(out + ".partial");
  std::ofstream(out + ".partial/source_modes_sha256") << "0123456789abcdef\n";
  try {
    run_transfer(modes_, out, draft());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.problem()).find("different modal model"), std::string::npos) << e.problem();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(TransferFiles, ZeroFrequencyModeIsRefused) {
  ModalModel bad = model_;
  bad.eigenvalues[1] = 0;
  const std::string path = (dir_ / "bad.modes.h5").string();
  write_modal_model(bad, path);
  const std::string out = (dir_ / "bad.ffat.h5").string();
  EXPECT_THROW(run_transfer(path, out, draft()), InputError);
  EXPECT_FALSE(fs::exists(out));
}

// A model that says "open" but whose surface is closed has no free edge: refused.
TEST_F(TransferFiles, ClosedSurfaceMarkedOpenIsRefused) {
  ModalModel open = model_;
  open.closed = false;
  const std::string path = (dir_ / "open.modes.h5").string();
  write_modal_model(open, path);
  const std::string out = (dir_ / "open.ffat.h5").string();
  try {
    run_transfer(path, out, draft());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.problem()).find("closed"), std::string::npos) << e.problem();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));  // nothing written at all
}

// The open-shell surrogate is a closed, consistently outward-oriented surface of volume about
// area × t; an open can's mode transfers to finite maps with positive radiation damping both as a
// two-sided screen (the default) and through the surrogate, and the two agree to the surrogate's
// O(t^0.8) error (the oscillating disk, below, has the exact answer).
TEST(TransferOpenShell, SurrogateIsClosedAndTheCanTransfersBothWays) {
  MeshSize size;
  size.triangles = 1500;
  const TriMesh can = make_can(0.08, 0.2, size);
  const double t = 2e-3;
  const ThickenedShell s = thicken_open_shell(can, t);
  EXPECT_EQ(build_edge_topology(s.surface).num_boundary_edges, 0);
  EXPECT_NEAR(signed_volume(s.surface), surface_area(can) * t, 0.05 * surface_area(can) * t);
  EXPECT_THROW(thicken_open_shell(s.surface, t), InputError);  // closed: nothing to thicken

  Material steel = load_material("steel");
  steel.thickness = 5e-4;
  ShellModesOptions o;
  o.solve.num_modes = 1;
  const ModalModel model = compute_shell_modes(can, steel, false, o);
  const fs::path dir = fs::temp_directory_path() / ("shellsound_open_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_modal_model(model, (dir / "can.modes.h5").string());
  std::complex<double> p[2];
  for (int surrogate = 0; surrogate < 2; ++surrogate) {
    TransferOptions options;
    options.preset = transfer_preset("draft");
    options.open_shell_surrogate = surrogate == 1;
    const std::string out = (dir / (surrogate ? "surrogate.ffat.h5" : "screen.ffat.h5")).string();
    run_transfer((dir / "can.modes.h5").string(), out, options);
    const FfatMaps maps = read_ffat_file(out);
    ASSERT_EQ(maps.modes.size(), 1u);
    EXPECT_GT(maps.radiation_damping[0], 0);
    p[surrogate] = maps.modes[0].pressure(Eigen::Vector3d(0.5, 0.1, 0.2));
    EXPECT_TRUE(std::isfinite(std::abs(p[surrogate])));
  }
  std::printf("open can, mode 0, |p| at (0.5, 0.1, 0.2): screen %.4e, surrogate (2 mm) %.4e Pa\n", std::abs(p[0]),
              std::abs(p[1]));
  EXPECT_NEAR(std::abs(p[1]) / std::abs(p[0]), 1.0, 0.1);
  fs::remove_all(dir);
}

// The hard open-shell case with an exact answer: a rigid disk (radius b, zero thickness, free
// edge) oscillating along its axis at kb = 0.05. Its two faces nearly cancel; what remains is a
// dipole whose strength is the disk's added mass m' = (8/3) ρ b³ (Lamb, Hydrodynamics §102), so
// that far away p r → ρ ω k (m'/ρ) U cos θ / (4π) = 2ρω²k b³ cos θ / (3π) at unit displacement
// amplitude, with corrections O((kb)²). As a two-sided screen the map converges to it at first
// order in the mesh size (the edge's r^-1/2 singularity): 500 → 2000 triangles halve the error,
// and the order-1 extrapolation lands within 1 %.
TEST(TransferOpenShell, OscillatingDiskScreenConvergesToTheExactDipole) {
  const double b = 0.1, kb = 0.05;
  TransferOptions options;
  const double c = options.medium.sound_speed, rho = options.medium.air_density;
  const double k = kb / b, omega = k * c;
  const double exact = 2 * rho * omega * omega * k * b * b * b / (3 * M_PI);
  double ratio[2];
  int n = 0;
  for (int triangles : {500, 2000}) {
    MeshSize size;
    size.triangles = triangles;
    const Radiator radiator = make_radiator(make_disc(b, size));
    ASSERT_TRUE(radiator.open_screen);
    ASSERT_EQ(radiator.sphere_radius, 0.0);
    const NeumannData g = [&](const Eigen::Vector3d&, const Eigen::Vector3d& normal) {
      return std::complex<double>(rho * omega * omega * normal.z());  // φ = (0, 0, 1)
    };
    const ModeTransfer m = transfer_one(radiator, omega, g, options);
    const double R = 1000 * b;
    const double axial = std::abs(m.map.pressure(R * Eigen::Vector3d(0, 0, 1))) * R;
    const double oblique = std::abs(m.map.pressure(R * Eigen::Vector3d(0.6, 0, 0.8))) * R;
    const double in_plane = std::abs(m.map.pressure(R * Eigen::Vector3d(0.6, 0.8, 0))) * R;
    ratio[n++] = axial / exact;
    std::printf("oscillating disk, kb = %.2f, %d triangles: far field / exact %.4f (cos θ = 0.8: %.4f of axial; "
                "in the plane %.1e), %lld unknowns, %.1f s\n",
                kb, triangles, axial / exact, oblique / axial, in_plane / axial, m.stats.unknowns, m.seconds);
    EXPECT_NEAR(axial / exact, 1.0, 0.08);
    EXPECT_NEAR(oblique / axial, 0.8, 0.01);  // a dipole
    EXPECT_LE(in_plane, 1e-2 * axial);        // the faces cancel exactly in the disk's plane
  }
  EXPECT_LE(std::abs(1 - ratio[1]), 0.6 * std::abs(1 - ratio[0]));  // converging
  const double extrapolated = 2 * ratio[1] - ratio[0];              // first order in h
  std::printf("first-order extrapolation: %.4f of exact\n", extrapolated);
  EXPECT_NEAR(extrapolated, 1.0, 0.01);

  // What `shellsound transfer` does with a fine modal mesh (4000 triangles, 3 mm): the air mesh
  // stands on the surface remeshed at 0.15 b = 15 mm, graded to 1/8 of that at the free edge
  // (standard preset): within 1.5 % (measured 1.0 %; 1.8 % at 1/4, draft; 0.6 % at 1/16, reference).
  MeshSize fine;
  fine.triangles = 4000;
  const Radiator radiator = make_radiator(make_disc(b, fine));
  const NeumannData g = [&](const Eigen::Vector3d&, const Eigen::Vector3d& normal) {
    return std::complex<double>(rho * omega * omega * normal.z());
  };
  const ModeTransfer m = transfer_modes(radiator, omega, {g}, options, -1, {""}, HUGE_VAL).front();
  const double R = 1000 * b;
  const double remeshed = std::abs(m.map.pressure(R * Eigen::Vector3d(0, 0, 1))) * R / exact;
  std::printf("remeshed screen (standard): far field / exact %.4f, %lld unknowns, %.1f s\n", remeshed,
              m.stats.unknowns, m.seconds);
  EXPECT_NEAR(remeshed, 1.0, 0.015);
}

// The default can's cavity resonance, a hard case for an open shell: the air inside the can (open
// top, length L = 0.2 m, radius a = 0.08 m) is a quarter-wave resonator, f₁ ≈ c / (4 (L + 0.61 a))
// with the unflanged end correction (Levine & Schwinger) = 344 Hz. Driven by its bottom moving
// as a rigid piston (the wall still), the far-field pressure, finite at every frequency (the
// open end radiates), peaks there: a sweep 300–400 Hz puts the peak within 5 % of f₁ (measured
// 352.5 Hz on these 600 triangles, 349.3 Hz on 1,500), far above the ends of the sweep.
TEST(TransferOpenShell, CanCavityResonanceIsFiniteAndWhereTheQuarterWaveSaysItIs) {
  const double a = 0.08, L = 0.2;
  MeshSize size;
  size.triangles = 600;
  const Radiator radiator = make_radiator(make_can(a, L, size));
  ASSERT_TRUE(radiator.open_screen);
  TransferOptions options;
  options.preset = transfer_preset("draft");
  const double c = options.medium.sound_speed, rho = options.medium.air_density;
  const double f1 = c / (4 * (L + 0.61 * a));
  std::vector<double> freqs, level;
  for (double f = 300; f <= 400 + 1e-9; f += 20) {
    const double omega = 2 * M_PI * f;
    // The bottom (z ≈ 0) moves along z; the wall does not.
    const NeumannData g = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& normal) {
      return std::complex<double>(std::abs(x.z()) < 1e-6 ? rho * omega * omega * normal.z() : 0.0);
    };
    const ModeTransfer m = transfer_one(radiator, omega, g, options);
    const double R = 100.0;
    // Per unit volume velocity of the piston (ω π a²), so that the drive does not rise with f.
    const double p = std::abs(m.map.pressure(R * Eigen::Vector3d(0, 0, 1))) * R / (omega * M_PI * a * a);
    ASSERT_TRUE(std::isfinite(p)) << f << " Hz";
    freqs.push_back(f);
    level.push_back(p);
    std::printf("can cavity: %.0f Hz: |p| r per unit volume velocity %.4e (%lld unknowns, %.1f s)\n", f, p,
                m.stats.unknowns, m.seconds);
  }
  const size_t peak = size_t(std::max_element(level.begin(), level.end()) - level.begin());
  ASSERT_GT(peak, 0u);
  ASSERT_LT(peak + 1, level.size());
  // The peak of the parabola through the three samples around the largest.
  const double y0 = level[peak - 1], y1 = level[peak], y2 = level[peak + 1];
  const double f_peak = freqs[peak] + 20 * 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2);
  std::printf("can cavity resonance: %.1f Hz against the quarter wave's %.1f Hz\n", f_peak, f1);
  EXPECT_NEAR(f_peak / f1, 1.0, 0.05);
  EXPECT_GT(y1, 2 * std::min(level.front(), level.back()));
}
