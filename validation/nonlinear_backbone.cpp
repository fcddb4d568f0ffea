#include "validation/nonlinear_backbone.h"

#include <cmath>

#include "common/log.h"
#include "meshes/generators.h"
#include "modal/object_modes.h"

#include <cstdio>
#include <string>
#include "modal/shell_energy.h"
#include "synthesis/nonlinear/full_order_shell.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/nonlinear/nonlinear_synthesis.h"
#include "synthesis/nonlinear/reduced_forces.h"

namespace shellsound {
namespace {

// Mean frequency from upward and downward zero crossings (linearly interpolated) of s(t_n),
// t_n = n·dt, skipping the first crossing.
double zero_crossing_frequency(const std::vector<double>& s, double dt) {
  std::vector<double> crossings;
  for (size_t n = 1; n < s.size(); ++n)
    if ((s[n - 1] < 0) != (s[n] < 0) && s[n] != s[n - 1])
      crossings.push_back((double(n - 1) + s[n - 1] / (s[n - 1] - s[n])) * dt);
  if (crossings.size() < 3) return 0;
  return 0.5 * double(crossings.size() - 2) / (crossings.back() - crossings[1]);
}

}  // namespace

std::vector<BackbonePoint> backbone_study(const ModalModel& model, const BackboneOptions& opt) {
  ReducedBasis basis = modal_basis(model, 0);
  if (opt.derivative_source_modes > 0) {
    ModalDerivativeOptions mdo;
    mdo.source_modes = opt.derivative_source_modes;
    basis = augment_with_modal_derivatives(model, basis, mdo);
  }
  const auto exact = make_exact_remainder(model, basis);
  const ShellEnergy energy(model.mesh, model.material, BendingModel::midedge,
                           parse_membrane_model(model.membrane_model));
  const Eigen::SparseMatrix<double> M = energy.mass_matrix(MassModel::lumped);
  const double w0 = std::sqrt(model.eigenvalues[0]), f0 = w0 / (2 * M_PI), h = model.material.thickness;
  const double max_phi = model.shapes[0].rowwise().norm().maxCoeff();
  const Eigen::VectorXd phi0_q = basis.U.col(0);
  // The full-order model's own small-amplitude frequency (1e-2 h), so that its shift is not
  // confused with Newmark's period error (ωh)²/12 at this step.
  FullOrderOptions fo;
  fo.time_step = 1.0 / (f0 * std::max(1, opt.full_steps_per_period));
  auto full_frequency = [&](double J, double stretch) {
    fo.steps = long(std::ceil((opt.periods + 0.5) * opt.full_steps_per_period * stretch));
    std::vector<double> coord;
    const Eigen::VectorXd Mphi = M * phi0_q;
    integrate_full_order(energy, M, J * phi0_q, fo,
                         [&](long, double, const Eigen::VectorXd& q) { coord.push_back(Mphi.dot(q)); });
    return zero_crossing_frequency(coord, fo.time_step);
  };
  const double full_linear_hz = opt.full_steps_per_period > 0 ? full_frequency(1e-2 * h / max_phi * w0, 1.0) : 0;
  std::vector<BackbonePoint> out;
  for (double a : opt.deflections_over_h) {
    BackbonePoint p;
    p.deflection_over_h = a;
    // q_0 = (J/ω) sin ωt peaks at a·h on the vertex where |φ_0| is largest.
    const double J = a * h / max_phi * w0;

    // Reduced: 44.1 kHz, the fundamental's coordinate alone heard.
    double t0 = wall_seconds();
    ModalOscillators osc;
    osc.lambda = basis.eigenvalues;
    osc.damping = Eigen::VectorXd::Zero(basis.dimension());
    osc.sample_rate = 44100;
    ModalImpulse imp;
    imp.time = 0;
    imp.modal = Eigen::VectorXd::Zero(basis.dimension());
    imp.modal[0] = J;
    Eigen::VectorXcd c = Eigen::VectorXcd::Zero(basis.dimension());
    c[0] = 1;
    const int n_red = int(std::ceil((opt.periods + 0.5) / f0 * 44100));
    const RemainderFunction rem = [&](const Eigen::VectorXd& q, Eigen::VectorXd* f) { return exact->evaluate(q, f); };
    NonlinearSynthesisOptions nso;
    nso.substeps = opt.substeps;
    nso.max_substeps = std::max(16, 4 * opt.substeps);
    nso.quasi_static_sweeps = opt.quasi_static_sweeps;
    if (opt.quasi_static_augmentation)
      for (int j : basis.mode_index) nso.quasi_static.push_back(j < 0);
    const auto red = synthesize_nonlinear(osc, {imp}, c, n_red, rem, nso).samples;
    p.reduced_hz = zero_crossing_frequency(red, 1.0 / 44100);
    p.reduced_seconds = wall_seconds() - t0;

    // Full order: implicit Newmark from v0 = J φ_0 (q-space, with the mode's edge angles).
    t0 = wall_seconds();
    if (opt.full_steps_per_period <= 0) {  // reduced model only
      p.reduced_shift = p.reduced_hz / f0 - 1;
      out.push_back(p);
      continue;
    }
    p.full_hz = full_frequency(J, 1 + 0.5 * a);
    p.full_seconds = wall_seconds() - t0;
    p.reduced_shift = p.reduced_hz / f0 - 1;  // the recursion is exact for the linear part
    p.full_shift = p.full_hz / full_linear_hz - 1;
    spdlog::info("backbone w/h {}: reduced {:.3f} Hz ({:+.2f} %), full {:.3f} Hz ({:+.2f} %), linear {:.3f} Hz", a,
                 p.reduced_hz, 100 * p.reduced_shift, p.full_hz, 100 * p.full_shift, f0);
    out.push_back(p);
  }
  return out;
}

std::string run_backbone_report() {
  struct Case {
    const char* name;
    TriMesh mesh;
    double thickness;
  };
  MeshSize size;
  size.triangles = 360;
  std::vector<Case> cases;
  cases.push_back({"steel can r 0.04 m, height 0.08 m, wall 0.5 mm", make_can(0.04, 0.08, size), 5e-4});
  size.triangles = 300;
  cases.push_back({"free steel plate 0.1 m x 0.08 m, 1 mm", make_plate(0.1, 0.08, size), 1e-3});
  std::string md =
      "# Backbone: the fundamental's frequency shift against amplitude\n\n"
      "f(A)/f(A→0) − 1 in %, undamped, from the fundamental's velocity alone; full order: the same shell energy "
      "in the full space (implicit Newmark, 80 steps per period, its own small-amplitude frequency as reference); "
      "reduced: 8 modes at 44.1 kHz, alone or with the modal derivatives of the first 4 held quasi-statically "
      "(solved at every step; and, for comparison, lagged one step, the scheme before 2026-12-15).\n";
  for (const Case& c : cases) {
    Material steel = load_material("steel");
    steel.thickness = c.thickness;
    ObjectModesOptions mo;
    mo.source = c.name;
    mo.solve.num_modes = 8;
    mo.solve.progress = false;
    const ModalModel model = compute_object_modes(c.mesh, false, steel, mo);
    BackboneOptions full;
    full.deflections_over_h = {0.5, 1.0};
    const auto ref = backbone_study(model, full);
    BackboneOptions aug = full;
    aug.full_steps_per_period = 0;
    aug.derivative_source_modes = 4;
    const auto with = backbone_study(model, aug);
    BackboneOptions lagged = aug;
    lagged.quasi_static_sweeps = 0;
    const auto lag = backbone_study(model, lagged);
    char line[400];
    std::snprintf(line, sizeof line,
                  "\n## %s (%d triangles), fundamental %.3f Hz\n\n| w/h | full order | reduced, 8 modes | reduced, 8 modes "
                  "+ derivatives | + derivatives, lagged | full-order time (s) |\n|---|---|---|---|---|---|\n",
                  c.name, c.mesh.num_triangles(), std::sqrt(model.eigenvalues[0]) / (2 * M_PI));
    md += line;
    for (size_t k = 0; k < ref.size(); ++k) {
      std::snprintf(line, sizeof line, "| %.2f | %+.3f | %+.3f | %+.3f | %+.3f | %.0f |\n", ref[k].deflection_over_h,
                    100 * ref[k].full_shift, 100 * ref[k].reduced_shift, 100 * with[k].reduced_shift,
                    100 * lag[k].reduced_shift, ref[k].full_seconds);
      md += line;
    }
  }
  return md;
}

}  // namespace shellsound
