// The transfer's cost model (transfer_cost.h). Its constants are fitted on the default can's
// whole run (217 modes to 5 kHz, standard preset, the 2-core Debian 12 machine alone) by
// scripts/transfer_cost_fit.py over that run's debug log. The fit, the command that remakes it
// and the prediction against each band: docs/performance.md, "The transfer cost model".
#include "acoustics/transfer_cost.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "acoustics/open_shell_surrogate.h"
#include "acoustics/transfer.h"
#include "acoustics/transfer_internal.h"

namespace shellsound::acoustics {

namespace {

// Tetrahedra gmsh makes against the size field's count E (estimate_tet_count) and the triangles
// it stands on: log T = a + p log E + q log triangles (fine surfaces grade to more tetrahedra than
// the integral counts: 1.6x at 2.3k remeshed screen triangles, 1.4x at the modal mesh's 20k).
constexpr double kTetsLogScale = 2.3048, kTetsPower = 0.5104, kTetsTrianglePower = 0.40583;
// A screen remeshed at size h (remesh_surface, the preset's free-edge ratio 1/8): about
// 2.306 A/h² triangles over its area A and 59.9 P/h more along its free edges' length P (fitted
// on the can's 15 remeshed bands, within 1.1 %).
constexpr double kRemeshTrianglesPerArea = 2.306, kRemeshTrianglesPerFreeEdge = 59.9;
// P2 unknowns per tetrahedron (vertices + edges; a screen's vertices twice).
constexpr double kUnknownsPerTet = 1.463;
// A mesh's set-up: gmsh's Delaunay refinement (slower the more screen triangles it embeds),
// the degrees of freedom, METIS and MUMPS's analysis, the air's K and M; seconds per tetrahedron.
constexpr double kMeshSecondsPerTet = 4.107e-05, kMeshSecondsPerTetPerTriangle = 6.386e-09;
// One factorization against x = log(N / 1e5): log t = c0 + c1 x + c2 x² (nested dissection's
// flops grow like N² at the top: 7.1e11 at 439k unknowns, 1.9e12 at 619k); a mesh's first is
// slower by kFirstFactorRatio (its memory touched for the first time). Factor bytes c (N/1e5)^p.
constexpr double kFactorLogSeconds[3] = {1.7709, 0.94744, 0.33723};
constexpr double kFirstFactorRatio = 1.233;
constexpr double kFactorBytes = 9.111e+08, kFactorBytesPower = 1.185;
// One mode solved by GMRES on its band's factorization, its map included:
// log t = c0 + c1 x + c2 x² + c3 log(f / 1 kHz) (more iterations at higher frequencies).
constexpr double kGmresModeLogSeconds[4] = {0.77189, -0.65213, 0.63563, 0.51699};
// A factorized frequency beyond its factorization: its solve, check and map, s per 1e5 unknowns.
constexpr double kDirectModeSecondsPer100k = 0.9031;
// The process beyond the factors: MUMPS's workspace (ICNTL(14) = 40 %) and the mesh, matrices
// and Krylov bases, bytes per unknown.
constexpr double kFactorWorkspace = 1.4, kBytesPerUnknown = 6000;

double log_quadratic(const double c[3], double n) {
  const double x = std::log(n / 1e5);
  return std::exp(c[0] + c[1] * x + c[2] * x * x);
}

double power_law(double c, double n, double p) { return c * std::pow(n / 1e5, p); }

}  // namespace

TransferCost estimate_transfer_cost(const ModalModel& model, const TransferOptions& options) {
  // What radiates, as run_transfer decides it.
  const bool use_surrogate = !model.closed && options.open_shell_surrogate;
  TriMesh surface = model.mesh;
  if (use_surrogate) {
    const double t = options.surrogate_thickness > 0 ? options.surrogate_thickness
                                                     : 0.02 * make_radiator(model.mesh).bounding_radius;
    surface = thicken_open_shell(model.mesh, t).surface;
  }
  const Radiator radiator = make_radiator(surface);
  const transfer_detail::TransferLayout layout = transfer_detail::transfer_layout(model, radiator, options);
  auto group_omega = [&](size_t g) { return std::sqrt(model.eigenvalues[layout.groups[g].front()]); };
  const double area = surface_area(radiator.surface);
  double free_edge_length = 0;
  for (const auto& e : build_edge_topology(radiator.surface).edges)
    if (e.tri[1] < 0)
      free_edge_length += (radiator.surface.vertices.row(e.v0) - radiator.surface.vertices.row(e.v1)).norm();

  TransferCost cost;
  cost.modes = model.num_modes();
  for (const std::vector<size_t>& mesh_bands : layout.meshes) {
    MeshCost m;
    double omega_min = HUGE_VAL, omega_max = 0, structural_wavelength = HUGE_VAL;
    for (const size_t b : mesh_bands) {
      for (const size_t g : layout.bands[b]) {
        omega_min = std::min(omega_min, group_omega(g));
        omega_max = std::max(omega_max, group_omega(g));
        m.modes += int(layout.groups[g].size());
      }
      structural_wavelength = std::min(structural_wavelength, layout.band_structural_wavelength(b));
    }
    if (!radiator.open_screen) structural_wavelength = 0;
    m.lo_hz = omega_min / (2 * M_PI);
    m.hi_hz = omega_max / (2 * M_PI);
    const transfer_detail::AirPlan plan =
        transfer_detail::plan_air(radiator, omega_min, omega_max, structural_wavelength, options);
    m.remeshed = plan.screen_size > 0;
    m.screen_size_m = plan.screen_size;
    m.surface_triangles = radiator.surface.num_triangles();
    if (m.remeshed) {
      const double h = plan.screen_size;
      m.surface_triangles = int(std::lround(kRemeshTrianglesPerArea * area / (h * h) +
                                            kRemeshTrianglesPerFreeEdge * free_edge_length / h));
    }
    // The tetrahedra of the generic path's domain; the shells path (sphere-like objects) meshes
    // hex shells instead, small next to these, and is counted as if it were tetrahedra.
    // A remeshed screen's mean edge: that of equilateral triangles of its count over its area
    // (its free edges' finer triangles bring the mean below the size asked for).
    const double surface_edge =
        m.remeshed ? std::sqrt(4 * area / (std::sqrt(3.0) * double(m.surface_triangles))) : 0.0;
    const double counted = double(estimate_tet_count(
        radiator.surface, transfer_detail::tetrahedra_spec(radiator, plan, options), surface_edge));
    m.tetrahedra = std::llround(std::exp(kTetsLogScale + kTetsPower * std::log(counted) +
                                         kTetsTrianglePower * std::log(double(m.surface_triangles))));
    const double n = kUnknownsPerTet * double(m.tetrahedra);
    m.unknowns = std::llround(n);
    m.mesh_seconds = double(m.tetrahedra) * (kMeshSecondsPerTet + kMeshSecondsPerTetPerTriangle * m.surface_triangles);
    m.factor_seconds = log_quadratic(kFactorLogSeconds, n);
    const double x = std::log(n / 1e5);
    m.factor_bytes = power_law(kFactorBytes, n, kFactorBytesPower);
    m.peak_bytes = kFactorWorkspace * m.factor_bytes + kBytesPerUnknown * n;
    for (size_t j = 0; j < mesh_bands.size(); ++j) {
      BandCost band;
      const std::vector<size_t>& band_groups = layout.bands[mesh_bands[j]];
      band.lo_hz = group_omega(band_groups.front()) / (2 * M_PI);
      band.hi_hz = group_omega(band_groups.back()) / (2 * M_PI);
      for (const size_t g : band_groups) band.modes += int(layout.groups[g].size());
      // One frequency factorized and solved directly, the others by GMRES.
      const double f_khz = std::sqrt(band.lo_hz * band.hi_hz) / 1e3;
      const double gmres_seconds = std::exp(kGmresModeLogSeconds[0] + kGmresModeLogSeconds[1] * x +
                                            kGmresModeLogSeconds[2] * x * x + kGmresModeLogSeconds[3] * std::log(f_khz));
      m.gmres_seconds = std::max(m.gmres_seconds, gmres_seconds);
      band.seconds = m.factor_seconds + kDirectModeSecondsPer100k * n / 1e5 + (band.modes - 1) * gmres_seconds;
      if (j == 0) band.seconds += m.mesh_seconds + (kFirstFactorRatio - 1) * m.factor_seconds;
      m.seconds += band.seconds;
      m.bands.push_back(band);
    }
    cost.seconds += m.seconds;
    cost.peak_bytes = std::max(cost.peak_bytes, m.peak_bytes);
    cost.meshes.push_back(std::move(m));
  }
  return cost;
}

std::string format_transfer_cost(const TransferCost& cost) {
  std::string s = "mesh band modes        f (Hz)    surface    tetrahedra   unknowns  seconds  memory (GB)\n";
  char line[200];
  for (size_t i = 0; i < cost.meshes.size(); ++i) {
    const MeshCost& m = cost.meshes[i];
    for (size_t j = 0; j < m.bands.size(); ++j) {
      const BandCost& b = m.bands[j];
      if (j == 0)
        std::snprintf(line, sizeof line, "%4zu %4zu %5d %7.1f-%-7.1f %7d%s %11lld %10lld %8.0f %12.1f\n", i, j, b.modes,
                      b.lo_hz, b.hi_hz, m.surface_triangles, m.remeshed ? "r" : " ", m.tetrahedra, m.unknowns, b.seconds,
                      m.peak_bytes / 1e9);
      else
        std::snprintf(line, sizeof line, "%4s %4zu %5d %7.1f-%-7.1f %8s %11s %10s %8.0f\n", "", j, b.modes, b.lo_hz,
                      b.hi_hz, "", "", "", b.seconds);
      s += line;
    }
  }
  s += "(surface: the triangles the air mesh stands on; r: a screen remeshed for its band)\n";
  std::snprintf(line, sizeof line, "total: %.0f s, peak %.1f GB\n", cost.seconds, cost.peak_bytes / 1e9);
  return s + line;
}

}  // namespace shellsound::acoustics
