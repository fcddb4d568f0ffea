#pragma once
// Mesh-convergence study of the thin-shell modes on the default can of docs/theory.md §0 (steel, r 0.08 m,
// h 0.2 m, open top, wall 0.5 mm): the same modes on a sequence of unstructured meshes whose
// edge length halves, with the observed order of convergence from three consecutive meshes,
// p = log(|f₁ − f₂| / |f₂ − f₃|) / log(h₁ / h₂)   (Richardson, no exact solution needed).
#include <string>
#include <vector>

#include "modal/shell_energy.h"

namespace shellsound {

struct ConvergenceLevel {
  int triangles = 0;
  double edge_length = 0;       // the target h
  std::vector<double> frequencies_hz;
  double solve_seconds = 0;
};

struct ConvergenceStudy {
  std::vector<ConvergenceLevel> levels;
  int modes = 0;
  // Observed order from each consecutive triple, for the sum of the first `modes` eigenvalues
  // (robust to the ordering of near-degenerate pairs, which meshes need not preserve).
  std::vector<double> observed_order;
  // Observed order of each mode's frequency from the last three levels.
  std::vector<double> mode_order;
  double median_mode_order = 0;
  // Richardson-extrapolated frequencies from the last two levels, assuming order 2.
  std::vector<double> extrapolated_hz;
};

// edge_lengths: decreasing, each half the previous (e.g. 0.008, 0.004, 0.002).
// junction_refinement: MeshSize's grading at the welded bottom edge (1 = uniform mesh).
ConvergenceStudy run_can_convergence(const std::vector<double>& edge_lengths, int modes,
                                     double junction_refinement = 0.25,
                                     MembraneModel membrane = MembraneModel::cst);
std::string convergence_markdown(const ConvergenceStudy& s);
std::string convergence_csv(const ConvergenceStudy& s);

}  // namespace shellsound
