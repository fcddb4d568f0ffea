// The open-shell surrogate's thickness study (transfer.h, surrogate_thickness_study).
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include "acoustics/open_shell_surrogate.h"
#include "acoustics/surface_field.h"
#include "acoustics/transfer.h"
#include "common/error.h"
#include "common/log.h"

namespace shellsound::acoustics {

using cplx = std::complex<double>;

std::vector<SurrogateStep> surrogate_thickness_study(const ModalModel& model, int mode, const TransferOptions& options,
                                                     double t0, double tolerance, int max_halvings) {
  if (model.closed) throw InputError("the surrogate study needs an open shell", "pass an open shell's modal model");
  if (mode < 0 || mode >= model.num_modes())
    throw InputError("mode " + std::to_string(mode) + " is not in the model", "pick a mode index below " +
                                                                                std::to_string(model.num_modes()));
  const double omega = std::sqrt(model.eigenvalues[mode]);
  const double rho = options.medium.air_density;
  std::mt19937 rng(options.seed + 1);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> directions(200);
  for (auto& d : directions) d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  std::vector<SurrogateStep> steps;
  std::vector<double> previous;
  double t = t0;
  for (int h = 0; h <= max_halvings; ++h, t /= 2) {
    const ThickenedShell surrogate = thicken_open_shell(model.mesh, t);
    const Radiator radiator = make_radiator(surrogate.surface);
    const SurfaceLocator locator(surrogate.surface, surrogate.flux_scale);
    RowMatrixX3d shape(surrogate.surface.num_vertices(), 3);
    for (int v = 0; v < shape.rows(); ++v) shape.row(v) = model.shapes[size_t(mode)].row(surrogate.source_vertex[size_t(v)]);
    const NeumannData g = [&](const Eigen::Vector3d& x, const Eigen::Vector3d&) {
      return cplx(rho * omega * omega * locator.normal_component(shape, x));
    };
    const ModeTransfer m = transfer_one(radiator, omega, g, options);
    std::vector<double> magnitude;
    for (const auto& d : directions) magnitude.push_back(std::abs(m.map.pressure(3 * radiator.bounding_radius * d)));
    SurrogateStep step;
    step.thickness = t;
    step.unknowns = m.stats.unknowns;
    step.seconds = m.seconds;
    if (!previous.empty()) {
      double diff = 0, scale = 0;
      for (size_t i = 0; i < magnitude.size(); ++i) {
        diff = std::max(diff, std::abs(magnitude[i] - previous[i]));
        scale = std::max(scale, magnitude[i]);
      }
      step.change = diff / scale;
    }
    spdlog::info("surrogate {:.3g} mm: |p| change {:.2e}, {} unknowns, {:.1f} s", t * 1e3, step.change,
                 step.unknowns, step.seconds);
    steps.push_back(step);
    if (step.change >= 0 && step.change < tolerance) break;
    previous = magnitude;
  }
  return steps;
}

}  // namespace shellsound::acoustics
