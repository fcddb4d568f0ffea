#include "validation/solid_checks.h"

#include <cmath>
#include <cstdio>

#include "common/log.h"
#include "meshes/generators.h"
#include "meshes/mesh_checks.h"
#include "modal/object_modes.h"
#include "modal/solid_modes.h"
#include "validation/box_meshes.h"
#include "validation/solid_common.h"
#include "validation/solid_references.h"

namespace shellsound {

namespace {

void fill_common(SolidCheck* c, const ModalModel& model, const TetMesh& tet, const ObjectModesReport& rep,
                 double mesh_seconds, double solve_seconds) {
  c->tetrahedra = tet.tetrahedra.rows();
  c->unknowns = rep.unknowns;
  c->rigid_modes_removed = model.rigid_modes_removed;
  c->max_residual = model.residuals.size() ? model.residuals.maxCoeff() : 0;
  c->min_wall_thickness = tet.min_wall_thickness;
  c->mesh_seconds = mesh_seconds;
  c->solve_seconds = solve_seconds;
  double volume = 0;
  vertex_weights(model, &volume);
  c->mass_error = rep.total_mass / (model.material.density * volume) - 1;
  for (int i = 0; i < model.num_modes(); ++i) c->frequencies_hz.push_back(model.frequency_hz(i));
}

struct Solved {
  ModalModel model;
  ObjectModesReport report;  // report.tetrahedra: the mesh
  double mesh_seconds = 0, solve_seconds = 0;
};

// The closed surface's solid through the one way to compute modes (modal/object_modes.h).
Solved mesh_and_solve(const TriMesh& surface, double max_edge, int fe_degree, int modes, const Material& mat,
                      const std::string& name, int elements_through = 2) {
  Solved s;
  ObjectModesOptions o;
  o.solid = true;
  o.source = name;
  o.fe_degree = fe_degree;
  o.tetrahedra.max_edge_length = max_edge;
  o.tetrahedra.min_elements_through_thickness = elements_through;
  o.solve.num_modes = modes;
  o.solve.progress = false;
  // The inertia count (one CHOLMOD simplicial LDLᵀ of K − λ_max M) costs about ten times the
  // supernodal factorization on 3-D P2 meshes (measured: 100 s against 9.5 s at 110k unknowns);
  // the studies identify every mode they use by shape instead.
  o.solve.verify_count = false;
  const double t0 = wall_seconds();
  s.model = compute_object_modes(surface, true, mat, o, &s.report);
  s.mesh_seconds = s.report.mesh_seconds;
  s.solve_seconds = wall_seconds() - t0 - s.mesh_seconds;
  return s;
}

}  // namespace

const ModeMatch* SolidCheck::find(const std::string& family, int order) const {
  for (const auto& m : matches)
    if (m.family == family && m.order == order) return &m;
  return nullptr;
}

SolidCheck check_free_bar(const BarSpec& spec) {
  const Material mat = load_material(spec.material);
  const double max_edge = spec.keep_surface_grid ? spec.spacing * std::sqrt(2.0) * (1 + 1e-9) : spec.spacing;
  const Solved s = mesh_and_solve(make_box_surface(spec.length, spec.width, spec.thickness, spec.spacing), max_edge,
                                  spec.fe_degree, spec.modes, mat, "bar", spec.keep_surface_grid ? 1 : spec.elements_through);
  SolidCheck c;
  char name[160];
  std::snprintf(name, sizeof name, "%s bar %.3g x %.3g x %.3g m, spacing %.3g m, P%d", spec.material.c_str(),
                spec.length, spec.width, spec.thickness, spec.spacing, spec.fe_degree);
  c.name = name;
  c.fe_degree = spec.fe_degree;
  c.spacing = spec.spacing;
  fill_common(&c, s.model, s.report.tetrahedra, s.report, s.mesh_seconds, s.solve_seconds);
  double volume = 0;
  const Eigen::VectorXd w = vertex_weights(s.model, &volume);
  for (const std::string family : {"bending", "axial", "torsion"}) {
    const Eigen::MatrixXd B = bar_fields(s.model.mesh.vertices, spec.length, family);
    std::vector<double> captured;
    for (int i = 0; i < s.model.num_modes(); ++i) captured.push_back(captured_fraction(s.model.shapes[size_t(i)], w, B));
    std::vector<double> ref;
    if (family == "bending") ref = timoshenko_free_free_hz(mat, spec.length, spec.width, spec.thickness, spec.bending_modes);
    for (int n = 1; family == "axial" && n <= spec.axial_modes; ++n) ref.push_back(axial_bar_hz(mat, spec.length, n));
    for (int n = 1; family == "torsion" && n <= spec.torsion_modes; ++n)
      ref.push_back(torsion_bar_hz(mat, spec.length, spec.width, spec.thickness, n));
    match_family(s.model, captured, family, ref, &c.matches);
  }
  return c;
}

SolidCheck check_free_sphere_solid(const SphereSpec& spec) {
  const Material mat = load_material(spec.material);
  MeshSize size;
  size.edge_length = spec.edge;
  TriMesh surface = make_sphere(spec.radius, size);
  ObjectModesOptions check;
  check.solid = true;
  check.units = LengthUnit::m;
  check.source = "sphere";
  prepare_object_mesh(surface, check);
  const Solved s = mesh_and_solve(surface, spec.edge, spec.fe_degree, spec.modes, mat, "sphere");
  SolidCheck c;
  char name[160];
  std::snprintf(name, sizeof name, "%s sphere a = %.3g m, edge %.3g m, P%d", spec.material.c_str(), spec.radius,
                spec.edge, spec.fe_degree);
  c.name = name;
  c.fe_degree = spec.fe_degree;
  c.spacing = spec.edge;
  fill_common(&c, s.model, s.report.tetrahedra, s.report, s.mesh_seconds, s.solve_seconds);
  double volume = 0;
  const Eigen::VectorXd w = vertex_weights(s.model, &volume);
  const Eigen::Vector3d centre = 0.5 * (s.model.mesh.vertices.colwise().minCoeff() + s.model.mesh.vertices.colwise().maxCoeff()).transpose();
  const double cs = std::sqrt(mat.youngs_modulus / (2 * (1 + mat.poisson_ratio)) / mat.density);
  const double fT = sphere_t2_omega_a_over_cs() * cs / (2 * kPi * spec.radius);
  const double fS = sphere_s2_omega_a_over_cs(mat.poisson_ratio) * cs / (2 * kPi * spec.radius);
  for (const bool toroidal : {true, false}) {
    const Eigen::MatrixXd B = sphere_fields(s.model.mesh.vertices, centre, spec.radius, toroidal);
    std::vector<double> captured;
    for (int i = 0; i < s.model.num_modes(); ++i) captured.push_back(captured_fraction(s.model.shapes[size_t(i)], w, B));
    match_family(s.model, captured, toroidal ? "T2" : "S2", std::vector<double>(5, toroidal ? fT : fS), &c.matches);
  }
  return c;
}

std::vector<ConvergenceRow> bar_bending_convergence(const BarSpec& spec, const std::vector<double>& spacings) {
  const Material mat = load_material(spec.material);
  std::vector<ConvergenceRow> rows;
  for (double sp : spacings) {
    const double t0 = wall_seconds();
    const double max_edge = spec.keep_surface_grid ? sp * std::sqrt(2.0) * (1 + 1e-9) : sp;
    const Solved s = mesh_and_solve(make_box_surface(spec.length, spec.width, spec.thickness, sp), max_edge, spec.fe_degree,
                                    spec.modes, mat, "bar", spec.keep_surface_grid ? 1 : spec.elements_through);
    double volume = 0;
    const Eigen::VectorXd w = vertex_weights(s.model, &volume);
    const Eigen::MatrixXd B = bar_fields(s.model.mesh.vertices, spec.length, "bending");
    ConvergenceRow row;
    row.spacing = sp;
    row.tetrahedra = s.report.tetrahedra.tetrahedra.rows();
    row.unknowns = s.report.unknowns;
    for (int i = 0; i < s.model.num_modes(); ++i)
      if (captured_fraction(s.model.shapes[size_t(i)], w, B) >= kIdentifyFraction) {
        row.eigenvalue = s.model.eigenvalues[i];
        row.frequency_hz = s.model.frequency_hz(i);
        break;
      }
    row.seconds = wall_seconds() - t0;
    rows.push_back(row);
  }
  return rows;
}

std::vector<ConvergenceRow> bar_bending_convergence_structured(const BarSpec& spec, const std::vector<int>& cells_through) {
  const Material mat = load_material(spec.material);
  std::vector<ConvergenceRow> rows;
  for (int n : cells_through) {
    const double t0 = wall_seconds();
    const TetMesh tet = make_box_tet_mesh(spec.length, spec.width, spec.thickness, n);
    SolidModesOptions so;
    so.fe_degree = spec.fe_degree;
    so.solve.num_modes = spec.modes;
    so.solve.progress = false;
    so.solve.verify_count = false;  // see mesh_and_solve
    SolidModesReport rep;
    const ModalModel model = compute_solid_modes(tet, mat, so, &rep);
    double volume = 0;
    const Eigen::VectorXd w = vertex_weights(model, &volume);
    const Eigen::MatrixXd B = bar_fields(model.mesh.vertices, spec.length, "bending");
    ConvergenceRow row;
    row.spacing = spec.thickness / n;
    row.tetrahedra = tet.tetrahedra.rows();
    row.unknowns = rep.unknowns;
    for (int i = 0; i < model.num_modes(); ++i)
      if (captured_fraction(model.shapes[size_t(i)], w, B) >= kIdentifyFraction) {
        row.eigenvalue = model.eigenvalues[i];
        row.frequency_hz = model.frequency_hz(i);
        break;
      }
    row.seconds = wall_seconds() - t0;
    rows.push_back(row);
  }
  return rows;
}

double observed_order(double s0, double s1, double s2, double d0, double d1) {
  if (!(s0 > s1 && s1 > s2 && s2 > 0) || !(d0 / d1 > 0)) return NAN;
  auto g = [&](double p) { return (std::pow(s0, p) - std::pow(s1, p)) / (std::pow(s1, p) - std::pow(s2, p)) - d0 / d1; };
  double lo = 0.25, hi = 16;
  if (g(lo) * g(hi) > 0) return NAN;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace shellsound
