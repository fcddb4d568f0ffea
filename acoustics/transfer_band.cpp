// One frequency band's solve (transfer.h, transfer_band): its steps are the air mesh and its
// solver, the order of the frequencies, and per frequency a factorization or GMRES near one, the
// solve, and each solution's map (transfer_mode_map.cpp).
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "acoustics/acoustic_domain_mesh.h"
#include "acoustics/transfer.h"
#include "acoustics/transfer_internal.h"
#include "common/error.h"
#include "common/log.h"
#include "meshes/gmsh_surface.h"

namespace shellsound::acoustics {

namespace {

using transfer_detail::kMaxExpansionDegree;

// Nodes per wavelength below which a wave on the air mesh is its discretization error (twice
// the two of the Nyquist limit, where the mesh's error waves peak).
constexpr int kResolvedNodesPerWavelength = 4;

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

// Every datum has a frequency that radiates, and the band's lists have one length.
void check_band(const TransferBand& band) {
  const size_t count = band.data.size();
  if (band.omegas.size() != count || (!band.solve.empty() && band.solve.size() != count) ||
      (!band.factor_band.empty() && band.factor_band.size() != count))
    throw std::invalid_argument("transfer_band: omegas, data, solve and factor_band differ in length");
  for (const double omega : band.omegas)
    if (!(omega > 0) || !std::isfinite(omega))
      throw InputError("a mode at " + std::to_string(omega / (2 * M_PI)) + " Hz cannot radiate",
                       "remove rigid or zero-frequency modes from the modal model");
}

// Shells for a sphere-like object and tetrahedra otherwise (automatic), or as asked.
MeshPath choose_mesh_path(const Radiator& radiator, const TransferOptions& options) {
  const TransferPreset& P = options.preset;
  MeshPath path = options.mesh_path;
  if (path == MeshPath::automatic) path = radiator.sphere_radius > 0 ? MeshPath::shells : MeshPath::generic;
  if (path == MeshPath::shells && radiator.sphere_radius <= 0)
    throw InputError("--mesh-path shells needs a sphere-like object (all vertices within 0.5 % of one radius)",
                     "use --mesh-path generic (or auto) for this object");
  if (P.uniform_layers && path != MeshPath::shells)
    throw InputError("the preset '" + P.name + "' (uniform hex layers) needs the shells path (a sphere-like object)",
                     "use another preset for this object");
  return path;
}

// One mesh serves every datum of the band: it is sized for the highest angular degree among
// them.
int band_angular_degree(const Radiator& radiator, const std::vector<NeumannData>& data, MeshPath path, double k_top,
                        int angular_degree) {
  const double a = radiator.bounding_radius;
  int degree = angular_degree;
  if (degree < 0) {
    degree = path == MeshPath::generic ? int(std::ceil(k_top * a)) + 2 : 0;
    if (path == MeshPath::shells)
      for (const NeumannData& g : data)
        degree = std::max(degree, transfer_detail::estimate_angular_degree(g, radiator.center, a));
  }
  return degree;
}

// The PML: from R_pml = (R_s, or the outermost sample shell)·(1 + gap) outwards, pml_thickness·a
// thick (on tetrahedra, within the preset's bounds in wavelengths).
PmlSpec band_pml(const TransferPreset& P, MeshPath path, double a, double lambda, double lambda_longest,
                 double h_simplex) {
  const bool multipole = P.sampling == "multipole";
  PmlSpec pml;
  pml.profile = P.pml_profile;
  pml.inner_radius = (multipole ? P.projection_radius : P.sample_outer) * a * (1 + P.pml_gap);
  // The hex shells grade their PML layers towards R_pml, which resolves the steep stretch of a
  // PML much thinner than the wavelength. Tetrahedra have uniform PML layers, so there the PML is
  // made at least a quarter wavelength thick instead (cheap: at low ka the elements are large).
  // Measured on the generic sphere at ka = 0.3 with 0.5a: 2.5 % (n = 0) to 160 % (n = 3).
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
  return pml;
}

// The air mesh's solver, and the highest degree the air mesh resolves on the expansion's sphere.
struct AirSolver {
  std::unique_ptr<HelmholtzPmlSolver> solver;
  int resolved_degree = kMaxExpansionDegree;
};

// Shells path: hex layers between the sphere and the PML's outer radius.
AirSolver solver_on_shells(const Radiator& radiator, const TransferOptions& options, const PmlSpec& pml, int degree,
                           double k_top, double h_wave) {
  const TransferPreset& P = options.preset;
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
  const double a = radiator.bounding_radius;
  const int n_eff = std::max(degree, 1);
  const int s_order = int(std::ceil(P.angular_points_per_order * n_eff / (4.0 * P.fe_degree)));
  const int s_wave = int(std::ceil((M_PI / 2) * std::min(k_top * a, double(n_eff)) / k_top / h_wave));
  spec.cells_per_cube_edge = std::max({P.min_cells_per_cube_edge, s_order, s_wave});
  // The equiangular cube sphere has 4 s p nodes around a great circle; a wave with fewer than
  // kResolvedNodesPerWavelength of them per wavelength is not one the FEM represents.
  AirSolver air;
  air.resolved_degree = 4 * spec.cells_per_cube_edge * P.fe_degree / kResolvedNodesPerWavelength;
  air.solver = HelmholtzPmlSolver::on_concentric_shells(spec, options.solver);
  return air;
}

// Generic path: tetrahedra (gmsh) about the object's surface, or about a remeshed copy of a
// screen's. The tetrahedra's size on the expansion's sphere depends on gmsh's grading from the
// object (not bounded here), so the generic path keeps every degree its expansion grows to.
AirSolver solver_on_tetrahedra(const Radiator& radiator, const transfer_detail::AirPlan& plan,
                               const TransferOptions& options) {
  const AcousticDomainSpec spec = transfer_detail::tetrahedra_spec(radiator, plan, options);
  TriMesh acoustic_surface;
  const TriMesh* surface = &radiator.surface;
  if (plan.screen_size > 0) {
    acoustic_surface = remesh_surface(radiator.surface, plan.screen_size, options.preset.free_edge_ratio);
    surface = &acoustic_surface;
    spdlog::debug("transfer: screen remeshed at {:.3g} mm: {} -> {} triangles", plan.screen_size * 1e3,
                  radiator.surface.num_triangles(), acoustic_surface.num_triangles());
  }
  const double t_mesh = wall_seconds();
  const TetDomainMesh mesh = make_acoustic_domain(*surface, spec);
  spdlog::debug("transfer: air mesh {:.1f} s", wall_seconds() - t_mesh);
  AirSolver air;
  air.solver =
      HelmholtzPmlSolver::on_tetrahedra(mesh, radiator.center, plan.pml, plan.simplex_degree, options.solver);
  return air;
}

// Refuse, before factorizing, a job that will not fit.
void refuse_if_too_large(HelmholtzPmlSolver& solver, double omega_max) {
  const double need = solver.estimate_factor_bytes(), have = available_memory_bytes();
  if (have > 0 && need > 0.8 * have) {
    std::ostringstream s;
    s << "the acoustic solve at " << omega_max / (2 * M_PI) << " Hz needs about " << need / 1e9 << " GB for "
      << solver.unknowns() << " unknowns; this machine has " << have / 1e9 << " GB available";
    throw InputError(s.str(), "use --preset draft, fewer or lower modes (--fmax when computing modes), or a machine "
                              "with more memory");
  }
}

// Held-out directions: a fixed pseudo-random set, fitted directly, against the grid's
// bilinear interpolation of Ψ1.
std::vector<Eigen::Vector3d> held_out_directions(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> held_out(48);
  for (auto& d : held_out) d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  return held_out;
}

// Distinct frequencies (a degenerate multiplet shares one), ascending; the factorization is
// made at the one nearest the band's geometric middle, and the others are solved near it.
struct SolveOrder {
  std::vector<double> frequencies;  // distinct angular frequencies, ascending
  size_t factor = 0;                // the one factorized
  std::vector<size_t> order;        // indices into frequencies: factor first, then the others ascending
};
SolveOrder solve_order(const std::vector<double>& omegas, double omega_min, double omega_max) {
  std::vector<double> frequencies(omegas);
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
  return {std::move(frequencies), factor, std::move(order)};
}

// The solver's factorization, made again only at another frequency.
struct Factorization {
  HelmholtzPmlSolver& solver;
  double sound_speed;
  double omega = 0;  // the angular frequency of the current factorization (0: none)
  void at(double w) {
    if (omega == w) return;
    solver.factorize(w / sound_speed, sound_speed);
    omega = w;
  }
};

// At most this many data iterate in lockstep (one multi-right-hand-side solve per iteration):
// the factors' solve costs 0.74 s for one right-hand side and 1.29 s for eight on the can's
// 439k unknowns, and little more is gained beyond.
constexpr size_t kMaxLockstepData = 12;

// How many data solve_near may take at once: what a quarter of the available memory holds.
size_t lockstep_data(const HelmholtzPmlSolver& solver, int max_iterations) {
  const double have = available_memory_bytes(), each = solver.solve_near_bytes_per_datum(max_iterations);
  if (!(have > 0) || !(each > 0)) return 1;
  return std::clamp(size_t(0.25 * have / each), size_t(1), kMaxLockstepData);
}

// Where datum `slot`'s field is written (empty: nowhere).
std::string vtu_path_of(const TransferBand& band, size_t slot) {
  return slot < band.vtu_paths.size() ? band.vtu_paths[slot] : std::string();
}

}  // namespace

namespace transfer_detail {

// A screen's air mesh needs faces that resolve the sound near the object and the data's
// variation, not the modal mesh's elements (20k on the default can, 3.7 mm, 419k unknowns at
// 55 Hz): the surface is remeshed when that is at least twice as coarse.
double screen_surface_size(const Radiator& radiator, double omega_top, double structural_wavelength,
                           const TransferOptions& options) {
  if (!radiator.open_screen || !(structural_wavelength > 0) || options.keep_object_triangles) return 0;
  const TransferPreset& P = options.preset;
  const double lambda = 2 * M_PI * options.medium.sound_speed / omega_top;
  const double h_simplex = std::min(P.fe_degree, 2) * lambda / P.points_per_wavelength;
  const double h_surface =
      std::min({P.max_layer_ratio * radiator.bounding_radius, structural_wavelength / 8, h_simplex});
  return h_surface > 2 * mean_edge_length(radiator.surface, build_edge_topology(radiator.surface)) ? h_surface : 0;
}

AirPlan plan_air(const Radiator& radiator, double omega_min, double omega_max, double structural_wavelength,
                 const TransferOptions& options) {
  const TransferPreset& P = options.preset;
  const double c = options.medium.sound_speed;
  AirPlan plan;
  plan.path = choose_mesh_path(radiator, options);
  plan.k_top = omega_max / c;
  plan.lambda = 2 * M_PI / plan.k_top;
  // Simplices of degree ≤ 2 only: P3 tetrahedra with deal.II 9.4's simplex quadrature crashed
  // here (reference preset), so the generic path keeps P2 and the preset's points per wavelength;
  // h_simplex is its far-field element size.
  plan.simplex_degree = std::min(P.fe_degree, 2);
  plan.h_simplex = plan.simplex_degree * plan.lambda / P.points_per_wavelength;
  plan.h_wave = P.fe_degree * plan.lambda / P.points_per_wavelength;
  plan.pml = band_pml(P, plan.path, radiator.bounding_radius, plan.lambda, 2 * M_PI * c / omega_min, plan.h_simplex);
  if (plan.path == MeshPath::generic)
    plan.screen_size = screen_surface_size(radiator, omega_max, structural_wavelength, options);
  return plan;
}

AcousticDomainSpec tetrahedra_spec(const Radiator& radiator, const AirPlan& plan, const TransferOptions& options) {
  const TransferPreset& P = options.preset;
  AcousticDomainSpec spec;
  spec.center = radiator.center;
  spec.pml_inner_radius = plan.pml.inner_radius;
  spec.outer_radius = plan.pml.outer_radius;
  spec.wavelength = plan.lambda;
  spec.points_per_wavelength = P.points_per_wavelength;
  spec.element_order = plan.simplex_degree;
  // Tetrahedra cannot grade across the PML as the hex layers do: a few uniform layers (the
  // hex path's count, uniform, made about 1M unknowns on a 0.1 m sphere).
  spec.pml_layers = P.generic_pml_layers;
  // Near the object fields vary on the object's scale: refine there (graded away from it).
  spec.surface_size_factor = std::min(1.0, P.max_layer_ratio * radiator.bounding_radius / plan.h_simplex);
  spec.open_screen = radiator.open_screen;
  return spec;
}

}  // namespace transfer_detail

std::vector<ModeTransfer> transfer_band(const Radiator& radiator, const TransferBand& band,
                                        const TransferOptions& options, int angular_degree,
                                        const std::function<void(size_t, const ModeTransfer&)>& on_done) {
  const double t_start = wall_seconds();
  const TransferPreset& P = options.preset;
  const double c = options.medium.sound_speed;
  check_band(band);
  const size_t count = band.data.size();
  auto to_solve = [&](size_t i) { return band.solve.empty() || band.solve[i]; };
  // The mesh is sized for the band's highest frequency (its shortest wavelength); the PML's
  // floor in wavelengths is taken at the lowest (its longest).
  const double omega_max = *std::max_element(band.omegas.begin(), band.omegas.end());
  const double omega_min = *std::min_element(band.omegas.begin(), band.omegas.end());
  const std::vector<NeumannData>& data = band.data;

  // The air mesh and its solver, for every datum of the band.
  const transfer_detail::AirPlan air_plan =
      transfer_detail::plan_air(radiator, omega_min, omega_max, band.structural_wavelength, options);
  const MeshPath path = air_plan.path;
  const int degree = band_angular_degree(radiator, data, path, air_plan.k_top, angular_degree);
  AirSolver air = path == MeshPath::shells
                      ? solver_on_shells(radiator, options, air_plan.pml, degree, air_plan.k_top, air_plan.h_wave)
                      : solver_on_tetrahedra(radiator, air_plan, options);
  HelmholtzPmlSolver& solver = *air.solver;
  refuse_if_too_large(solver, omega_max);
  const std::vector<Eigen::Vector3d> held_out = held_out_directions(options.seed);
  const transfer_detail::MapSetting setting{radiator, options, path, degree, air.resolved_degree, held_out};

  // Each factorization band in turn: its factorization, at its middle frequency (even when none of
  // its data is to be solved: --modes must give the same maps as a run of every mode), its data
  // solved directly; then its other frequencies' data, ascending, by GMRES on that factorization
  // in lockstep groups; a datum GMRES does not bring to the tolerance is solved on a
  // factorization of its own frequency, after all the others, so that the band's factorization
  // is made once.
  Factorization factorization{solver, c};
  std::vector<ModeTransfer> results(count);
  std::vector<char> finished(count, 0);
  double unshared = wall_seconds() - t_start;  // set-up not yet charged to a mode (mesh, factorization)
  auto factor_band_of = [&](size_t i) { return band.factor_band.empty() ? 0 : band.factor_band[i]; };
  const int factor_bands =
      band.factor_band.empty() ? 1 : *std::max_element(band.factor_band.begin(), band.factor_band.end()) + 1;
  for (int fb = 0; fb < factor_bands; ++fb) {
    std::vector<double> fb_omegas;
    bool any_to_solve = false;
    for (size_t i = 0; i < count; ++i)
      if (factor_band_of(i) == fb) fb_omegas.push_back(band.omegas[i]), any_to_solve = any_to_solve || to_solve(i);
    if (!any_to_solve) continue;  // its factorization serves its own data only
    const SolveOrder plan = solve_order(fb_omegas, *std::min_element(fb_omegas.begin(), fb_omegas.end()),
                                        *std::max_element(fb_omegas.begin(), fb_omegas.end()));
    const double factor_omega = plan.frequencies[plan.factor];
    auto slots_at = [&](double omega) {
      std::vector<size_t> slots;
      for (size_t i = 0; i < count; ++i)
        if (factor_band_of(i) == fb && band.omegas[i] == omega && to_solve(i) && !finished[i]) slots.push_back(i);
      return slots;
    };
    // Maps the solver's solutions `solution[j]` of the data `slots[j]` and hands them on, sharing
    // `seconds` (and the unshared set-up) between them.
    auto map_and_report = [&](const std::vector<size_t>& slots, const std::vector<int>& solution,
                              const std::vector<int>& iterations, double seconds) {
      const double t_map = wall_seconds();
      for (size_t j = 0; j < slots.size(); ++j) {
        const size_t i = slots[j];
        transfer_detail::map_solution(solver, solution[j], band.omegas[i], vtu_path_of(band, i), setting, &results[i]);
        results[i].factored_at_hz = factorization.omega / (2 * M_PI);
        results[i].stats.iterations = iterations[j];
        finished[i] = 1;
      }
      const double each = (seconds + wall_seconds() - t_map + unshared) / double(slots.size());
      unshared = 0;
      for (const size_t i : slots) {
        results[i].seconds = results[i].map.solve_seconds = each;
        if (on_done) on_done(i, results[i]);
      }
    };
    auto solve_directly = [&](double omega) {
      const std::vector<size_t> slots = slots_at(omega);
      const double t0 = wall_seconds();
      factorization.at(omega);
      if (slots.empty()) {
        unshared += wall_seconds() - t0;
        return;
      }
      std::vector<NeumannData> group;
      std::vector<int> solution;
      for (const size_t i : slots) group.push_back(data[i]), solution.push_back(int(solution.size()));
      solver.solve(group);
      const HelmholtzStats& st = solver.stats();
      spdlog::debug("transfer: {:.1f} Hz factorized and solved in {:.1f} s: assembly {:.1f} s, factorization {:.1f} s, "
                    "solve {:.1f} s", omega / (2 * M_PI), wall_seconds() - t0, st.assemble_seconds, st.factor_seconds,
                    st.solve_seconds);
      map_and_report(slots, solution, std::vector<int>(slots.size(), 0), wall_seconds() - t0);
    };
    solve_directly(factor_omega);

    std::vector<size_t> near;  // the other data, ascending in frequency
    for (const size_t f : plan.order)
      if (f != plan.factor)
        for (const size_t i : slots_at(plan.frequencies[f])) near.push_back(i);
    if (P.band_max_iterations > 0 && !near.empty()) {
      const size_t batch = lockstep_data(solver, P.band_max_iterations);
      for (size_t first = 0; first < near.size(); first += batch) {
        const std::vector<size_t> slots(near.begin() + long(first),
                                        near.begin() + long(std::min(near.size(), first + batch)));
        std::vector<double> ks;
        std::vector<NeumannData> group;
        for (const size_t i : slots) ks.push_back(band.omegas[i] / c), group.push_back(data[i]);
        const double t0 = wall_seconds();
        factorization.at(factor_omega);
        const std::vector<int> iterations = solver.solve_near(ks, group, P.band_tolerance, P.band_max_iterations);
        const HelmholtzStats& st = solver.stats();
        spdlog::debug("transfer: {} data at {:.1f}-{:.1f} Hz by GMRES on the {:.1f} Hz factorization in {:.1f} s (at "
                      "most {} iterations): assembly {:.1f} s, iterations {:.1f} s",
                      slots.size(), band.omegas[slots.front()] / (2 * M_PI), band.omegas[slots.back()] / (2 * M_PI),
                      factor_omega / (2 * M_PI), wall_seconds() - t0, st.iterations, st.assemble_seconds,
                      st.solve_seconds);
        std::vector<size_t> converged;
        std::vector<int> solution, converged_iterations;
        for (size_t j = 0; j < slots.size(); ++j) {
          if (iterations[j] > 0) {
            converged.push_back(slots[j]);
            solution.push_back(int(j));
            converged_iterations.push_back(iterations[j]);
          } else {
            spdlog::info("transfer: {:.1f} Hz: GMRES on the {:.1f} Hz factorization did not reach {:.0e} in {} "
                         "iterations; factorizing at {:.1f} Hz", band.omegas[slots[j]] / (2 * M_PI),
                         factor_omega / (2 * M_PI), P.band_tolerance, P.band_max_iterations,
                         band.omegas[slots[j]] / (2 * M_PI));
          }
        }
        if (!converged.empty()) map_and_report(converged, solution, converged_iterations, wall_seconds() - t0);
      }
    }
    // What is left (GMRES did not converge, or the preset has no iterations): factorized, ascending.
    for (const size_t f : plan.order)
      if (f != plan.factor && !slots_at(plan.frequencies[f]).empty()) solve_directly(plan.frequencies[f]);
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

}  // namespace shellsound::acoustics
