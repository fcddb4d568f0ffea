#pragma once
// Validation of the solid modal analysis (modal/solid_modes.h) against exact and beam-theory
// references (docs/theory.md §4.4–§4.5): the free–free bar (Timoshenko bending across the thin
// side, axial, Saint-Venant torsion), the free solid sphere (Lamb's T₂ and S₂ multiplets), and
// shear locking of linear against quadratic tetrahedra. Modes are identified by shape: the
// fraction of a mode's vertex-lumped mass norm captured by a family of fields (least squares).
// The tests assert on these results; `shellsound validate solids` writes them as a report.
//
// The parts: validation/solid_references.h (exact references), validation/box_meshes.h (the bar's
// meshes), validation/mode_identification.h (captured fractions), validation/solid_checks.h (the
// checks and convergence); the two studies declared below are in solid_report.cpp and
// solid_cost_study.cpp.
#include <string>

#include "validation/box_meshes.h"
#include "validation/mode_identification.h"
#include "validation/solid_checks.h"
#include "validation/solid_references.h"

namespace shellsound {

// The `validate solids` report (Markdown).
struct SolidStudyOptions {
  bool quick = false;  // smaller convergence meshes (for a fast look)
};
std::string run_solid_study(const SolidStudyOptions& options);

// The `validate solids-cost` benchmark (Markdown): error of the first weak-axis bending frequency
// of the free-free aluminium bar (0.3 x 0.02 x 0.01 m, L/h = 30) against the cost of P1 and P2 on
// the structured meshes make_box_tet_mesh; P1 is refined until it reaches the error of the
// coarsest-but-one P2 mesh, until its estimated peak memory (the factor, and the process's RSS
// scaled from the last run's RSS-to-factor ratio) passes 20 GB, or until its estimated time passes
// `time_limit_s` (0: no time limit); beyond that its cost is extrapolated.
std::string run_solid_cost_study(double time_limit_s = 120);

}  // namespace shellsound
