#include "validation/convergence.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/log.h"
#include "meshes/generators.h"
#include "modal/object_modes.h"

namespace shellsound {

ConvergenceStudy run_can_convergence(const std::vector<double>& edge_lengths, int modes, double junction_refinement,
                                     MembraneModel membrane) {
  ConvergenceStudy study;
  study.modes = modes;
  Material steel = load_material("steel");
  steel.thickness = 5e-4;
  std::vector<double> eigen_sums;
  for (double h : edge_lengths) {
    MeshSize size;
    size.edge_length = h;
    size.junction_refinement = junction_refinement;
    const TriMesh can = make_can(0.08, 0.2, size);
    ObjectModesOptions opt;
    opt.source = "default can";
    opt.solve.num_modes = modes;
    opt.solve.progress = false;
    opt.shell.membrane = membrane;
    const double t0 = wall_seconds();
    const ModalModel model = compute_object_modes(can, false, steel, opt);
    ConvergenceLevel level;
    level.triangles = can.num_triangles();
    level.edge_length = h;
    level.solve_seconds = wall_seconds() - t0;
    double sum = 0;
    for (int i = 0; i < model.num_modes(); ++i) {
      level.frequencies_hz.push_back(model.frequency_hz(i));
      sum += model.eigenvalues[i];
    }
    eigen_sums.push_back(sum);
    spdlog::info("convergence: h = {:.4g} m, {} triangles, {:.1f} s", h, level.triangles, level.solve_seconds);
    study.levels.push_back(level);
  }
  for (size_t k = 0; k + 2 < eigen_sums.size(); ++k) {
    const double d1 = std::abs(eigen_sums[k] - eigen_sums[k + 1]), d2 = std::abs(eigen_sums[k + 1] - eigen_sums[k + 2]);
    study.observed_order.push_back(std::log(d1 / d2) / std::log(edge_lengths[k] / edge_lengths[k + 1]));
  }
  if (study.levels.size() >= 3) {
    const size_t L = study.levels.size();
    const double ratio = std::log(edge_lengths[L - 3] / edge_lengths[L - 2]);
    for (int i = 0; i < modes; ++i) {
      const double f1 = study.levels[L - 3].frequencies_hz[i], f2 = study.levels[L - 2].frequencies_hz[i],
                   f3 = study.levels[L - 1].frequencies_hz[i];
      study.mode_order.push_back(std::log(std::abs(f1 - f2) / std::abs(f2 - f3)) / ratio);
    }
    std::vector<double> sorted = study.mode_order;
    std::sort(sorted.begin(), sorted.end());
    study.median_mode_order = sorted[sorted.size() / 2];
  }
  if (study.levels.size() >= 2) {
    const auto& a = study.levels[study.levels.size() - 2].frequencies_hz;
    const auto& b = study.levels.back().frequencies_hz;
    const double r2 = std::pow(edge_lengths[edge_lengths.size() - 2] / edge_lengths.back(), 2);
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
      study.extrapolated_hz.push_back(std::sqrt((r2 * b[i] * b[i] - a[i] * a[i]) / (r2 - 1)));  // λ ∝ f², error ∝ h²
  }
  return study;
}

std::string convergence_markdown(const ConvergenceStudy& s) {
  std::ostringstream md;
  md << "| mode |";
  for (const auto& l : s.levels) md << " h = " << l.edge_length * 1e3 << " mm (" << l.triangles << " tri) |";
  md << " extrapolated | error of finest | observed order |\n|---|";
  for (size_t i = 0; i <= s.levels.size(); ++i) md << "---|";
  md << "---|---|\n";
  for (int i = 0; i < s.modes; ++i) {
    md << "| " << i << " |";
    for (const auto& l : s.levels) md << " " << l.frequencies_hz[i] << " |";
    const double ex = i < int(s.extrapolated_hz.size()) ? s.extrapolated_hz[i] : NAN;
    md << " " << ex << " | " << (s.levels.back().frequencies_hz[i] / ex - 1) * 100 << " % | "
       << (i < int(s.mode_order.size()) ? s.mode_order[i] : NAN) << " |\n";
  }
  md << "| solve time (s) |";
  for (const auto& l : s.levels) md << " " << l.solve_seconds << " |";
  md << " | | |\n\nObserved order of convergence: median over the modes " << s.median_mode_order
     << "; of the sum of the first " << s.modes << " eigenvalues:";
  for (double p : s.observed_order) md << " " << p;
  md << ". Expected: 2 for smooth modes (CST membrane and Morley-type bending, eigenvalue error O(h²)); "
        "less for modes that bend the welded bottom edge, where the stress is singular and uniform "
        "refinement converges more slowly.\n";
  return md.str();
}

std::string convergence_csv(const ConvergenceStudy& s) {
  std::ostringstream csv;
  csv << "level,triangles,edge_length_m,solve_seconds,mode,frequency_hz\n";
  for (size_t k = 0; k < s.levels.size(); ++k)
    for (size_t i = 0; i < s.levels[k].frequencies_hz.size(); ++i)
      csv << k << "," << s.levels[k].triangles << "," << s.levels[k].edge_length << "," << s.levels[k].solve_seconds
          << "," << i << "," << s.levels[k].frequencies_hz[i] << "\n";
  return csv.str();
}

}  // namespace shellsound
