#include <cmath>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "common/log.h"
#include "modal/material.h"
#include "modal/solid_modes.h"
#include "validation/box_meshes.h"
#include "validation/mode_identification.h"
#include "validation/solid_common.h"
#include "validation/solid_validation.h"

namespace shellsound {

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
  so.solve.verify_count = false;  // see mesh_and_solve (solid_checks.cpp); the mode is identified by shape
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
