// The `validate solids` report (run_solid_study): the checks of validation/solid_checks.h as
// Markdown tables.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "modal/material.h"
#include "validation/solid_common.h"
#include "validation/solid_validation.h"

namespace shellsound {

namespace {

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

}  // namespace shellsound
