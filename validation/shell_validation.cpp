#include "validation/shell_validation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/log.h"
#include "meshes/generators.h"
#include "modal/object_modes.h"
#include "validation/shell_references.h"

namespace shellsound {
namespace {

ModalModel solve(const TriMesh& mesh, const Material& mat, bool closed, EigenSolveOptions so,
                 MassModel mass = MassModel::lumped, MembraneModel membrane = MembraneModel::cst) {
  ObjectModesOptions opt;
  opt.source = "sphere or plate";
  opt.solve = so;
  opt.shell.mass = mass;
  opt.shell.membrane = membrane;
  opt.solve.progress = false;
  return compute_object_modes(mesh, closed, mat, opt);
}

// The model's own mass matrix on the vertex coordinates, rebuilt from its mesh and material.
Eigen::SparseMatrix<double> vertex_mass(const ModalModel& model) {
  const ShellEnergy energy(model.mesh, model.material, parse_bending_model(model.bending_model),
                           parse_membrane_model(model.membrane_model));
  const int nv = 3 * model.mesh.num_vertices();
  return energy.mass_matrix(parse_mass_model(model.mass_model)).topLeftCorner(nv, nv);
}

double max_mass_orthonormality_error(const ModalModel& model) {
  Eigen::MatrixXd Phi(3 * model.mesh.num_vertices(), model.num_modes());
  for (int i = 0; i < model.num_modes(); ++i)
    Phi.col(i) = Eigen::Map<const Eigen::VectorXd>(model.shapes[i].data(), model.shapes[i].size());
  const Eigen::MatrixXd G = Phi.transpose() * (vertex_mass(model) * Phi);
  return (G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff();
}

Material steel_nu(double nu, double thickness) {
  Material m = load_material("steel");
  m.poisson_ratio = nu;
  m.thickness = thickness;
  return m;
}

PlateCheck check_plate(const std::string& name, const TriMesh& mesh, const Material& mat, double length,
                       const std::vector<double>& lambda2) {
  EigenSolveOptions so;
  so.num_modes = int(lambda2.size());
  const ModalModel model = solve(mesh, mat, false, so);
  PlateCheck c;
  c.name = name;
  c.triangles = mesh.num_triangles();
  for (size_t i = 0; i < lambda2.size(); ++i) {
    c.exact_hz.push_back(plate_frequency_hz(lambda2[i], length, mat));
    c.computed_hz.push_back(model.frequency_hz(int(i)));
    c.max_relative_error = std::max(c.max_relative_error, std::abs(c.computed_hz[i] / c.exact_hz[i] - 1));
  }
  return c;
}

}  // namespace

SphereCheck check_free_sphere(const TriMesh& mesh, double R, const Material& mat, MassModel mass,
                              MembraneModel membrane) {
  const double t0 = wall_seconds();
  SphereCheck out;
  out.triangles = mesh.num_triangles();
  // Lower branch n = 2..8: 77 modes, with room for interleaved torsional ones.
  EigenSolveOptions so;
  so.num_modes = 100;
  const ModalModel model = solve(mesh, mat, true, so, mass, membrane);
  out.rigid_modes_removed = model.rigid_modes_removed;
  out.max_residual = model.residuals.maxCoeff();
  out.max_orthonormality_error = max_mass_orthonormality_error(model);
  std::vector<std::vector<double>> fractions(model.num_modes());
  for (int i = 0; i < model.num_modes(); ++i) fractions[i] = radial_degree_fractions(mesh, model.shapes[i], 12);
  std::vector<double> radial(model.num_modes());
  for (int i = 0; i < model.num_modes(); ++i) radial[i] = radial_fraction(mesh, model.shapes[i]);
  for (int n = 2; n <= 8; ++n) {
    MultipletCheck mc;
    mc.degree = n;
    mc.exact_hz = sphere_lower_branch_hz(n, R, mat);
    std::vector<int> candidates;
    for (int i = 0; i < model.num_modes(); ++i)
      if (fractions[i][n] >= 0.99) candidates.push_back(i);
    mc.candidates = int(candidates.size());
    // Where a discretization couples the lower branch to a nearly degenerate torsional
    // multiplet (no radial motion of its own), the hybrids' radial parts are degree n too; the
    // lower-branch members are then the 2n+1 most radial of them.
    if (int(candidates.size()) > 2 * n + 1) {
      std::stable_sort(candidates.begin(), candidates.end(), [&](int a, int b) { return radial[a] > radial[b]; });
      candidates.resize(2 * n + 1);
      std::sort(candidates.begin(), candidates.end());
    }
    double lo = 1e300, hi = 0;
    for (int i : candidates) {
      const double f = model.frequency_hz(i);
      mc.members.push_back(i);
      mc.frequencies_hz.push_back(f);
      mc.max_relative_error = std::max(mc.max_relative_error, std::abs(f / mc.exact_hz - 1));
      lo = std::min(lo, f), hi = std::max(hi, f);
    }
    mc.spread = mc.members.empty() ? 0 : (hi - lo) / lo;
    out.lower_branch.push_back(mc);
  }
  // Torsional n = 2, by a shift inside its band. Each exact torsional shape must lie in the
  // band's modes at its frequency; on unstructured meshes the multiplet hybridizes with
  // lower-branch modes of nearly the same frequency, so the match is by subspace.
  out.torsional_exact_hz = sphere_torsional_hz(2, R, mat);
  EigenSolveOptions band;
  // Narrow bands: thin shells have hundreds of high-order modes per percent up there.
  band.band_lo_hz = 0.99 * out.torsional_exact_hz;
  band.band_hi_hz = 1.01 * out.torsional_exact_hz;
  const ModalModel t_model = solve(mesh, mat, true, band, mass, membrane);
  const Eigen::MatrixXd fields = torsional2_fields(mesh);
  const Eigen::SparseMatrix<double> t_mass = vertex_mass(t_model);
  for (int k = 0; k < 5; ++k) {
    const FieldMatch fm = match_field(t_mass, t_model.shapes, t_model.eigenvalues, fields.col(k));
    out.torsional_captured.push_back(fm.captured);
    out.torsional_hz.push_back(fm.frequency_hz);
  }
  out.max_residual = std::max(out.max_residual, t_model.residuals.maxCoeff());
  // The breathing mode, hundreds of modes up, by a shift inside its band, identified by shape.
  out.breathing_exact_hz = sphere_breathing_hz(R, mat);
  band.band_lo_hz = 0.995 * out.breathing_exact_hz;
  band.band_hi_hz = 1.005 * out.breathing_exact_hz;
  const ModalModel b_model = solve(mesh, mat, true, band, mass, membrane);
  for (int i = 0; i < b_model.num_modes(); ++i)
    if (breathing_fraction(mesh, b_model.shapes[i]) >= 0.95) out.breathing_hz.push_back(b_model.frequency_hz(i));
  // On very thin shells the breathing mode sits among hundreds of high-order modes and
  // hybridizes with them; the subspace match stays meaningful there.
  Eigen::VectorXd uniform_radial(3 * mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    uniform_radial.segment<3>(3 * v) = mesh.vertices.row(v).normalized().transpose();
  const FieldMatch bm = match_field(vertex_mass(b_model), b_model.shapes, b_model.eigenvalues, uniform_radial);
  out.breathing_captured = bm.captured;
  out.breathing_subspace_hz = bm.frequency_hz;
  out.max_residual = std::max(out.max_residual, b_model.residuals.maxCoeff());
  out.seconds = wall_seconds() - t0;
  return out;
}

PlateCheck check_square_plate(int triangles) {
  const double a = 0.2;
  MeshSize size;
  size.triangles = triangles;
  return check_plate("free square plate 0.2 m, 1 mm, nu 0.3 (docs/theory.md §4.3)", make_plate(a, a, size),
                     steel_nu(0.3, 1e-3), a, {13.468, 19.596, 24.270, 34.801, 34.801});
}

PlateCheck check_circular_plate(int triangles) {
  const double radius = 0.1;
  MeshSize size;
  size.triangles = triangles;
  return check_plate("free circular plate r 0.1 m, 1 mm, nu 0.3 (docs/theory.md §4.2)", make_disc(radius, size),
                     steel_nu(0.3, 1e-3), radius, {5.3583, 5.3583, 9.0031, 12.439, 12.439});
}

std::string shells_validation_markdown(const std::vector<std::pair<std::string, SphereCheck>>& spheres,
                                       const std::vector<PlateCheck>& plates) {
  std::ostringstream md;
  md.precision(5);
  md << "# Thin-shell modes against exact solutions\n\n";
  for (const auto& [name, s] : spheres) {
    md << "## Free spherical shell, " << name << " (" << s.triangles << " triangles, " << s.seconds << " s)\n\n"
       << "Rigid modes removed: " << s.rigid_modes_removed << "; max backward error " << s.max_residual
       << "; max |PhiT M Phi - I| " << s.max_orthonormality_error << ".\n\n"
       << "| n | exact (Hz) | modes with >= 0.99 of u_r in degree n | computed (Hz) | max error | spread |\n"
       << "|---|---|---|---|---|---|\n";
    for (const auto& m : s.lower_branch) {
      md << "| " << m.degree << " | " << m.exact_hz << " | " << m.members.size() << " of " << 2 * m.degree + 1
         << (m.candidates > 2 * m.degree + 1 ? " (most radial of " + std::to_string(m.candidates) + ")" : "") << " |";
      if (!m.frequencies_hz.empty())
        md << " " << *std::min_element(m.frequencies_hz.begin(), m.frequencies_hz.end()) << " .. "
           << *std::max_element(m.frequencies_hz.begin(), m.frequencies_hz.end());
      md << " | " << m.max_relative_error * 100 << " % | " << m.spread * 100 << " % |\n";
    }
    md << "\nTorsional n = 2, exact " << s.torsional_exact_hz << " Hz; per exact field, fraction captured by the band's "
       << "modes and its frequency there:";
    for (size_t k = 0; k < s.torsional_hz.size(); ++k)
      md << " " << s.torsional_captured[k] << " at " << s.torsional_hz[k] << " Hz;";
    md << "\n\nBreathing mode, exact " << s.breathing_exact_hz << " Hz; modes with >= 0.95 breathing shape:";
    for (double f : s.breathing_hz) md << " " << f << " Hz (" << (f / s.breathing_exact_hz - 1) * 100 << " %)";
    md << "; exact shape captured " << s.breathing_captured << " by the band's modes, at " << s.breathing_subspace_hz
       << " Hz (" << (s.breathing_subspace_hz / s.breathing_exact_hz - 1) * 100 << " %)";
    md << "\n\n";
  }
  for (const auto& p : plates) {
    md << "## " << p.name << ", " << p.triangles << " triangles\n\n| mode | exact (Hz) | computed (Hz) | error |\n|---|---|---|---|\n";
    for (size_t i = 0; i < p.exact_hz.size(); ++i)
      md << "| " << i << " | " << p.exact_hz[i] << " | " << p.computed_hz[i] << " | "
         << (p.computed_hz[i] / p.exact_hz[i] - 1) * 100 << " % |\n";
    md << "\n";
  }
  return md.str();
}

}  // namespace shellsound
