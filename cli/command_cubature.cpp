// shellsound cubature obj.modes.h5 -o obj.cubature.h5 [--tolerance 0.05] [--max-points C] [--modes r]
// Trains the optimized cubature of the reduced nonlinear remainder (synthesis/nonlinear/cubature.h) and
// prints its training history and held-out errors.
#include <cstdio>
#include <memory>
#include <string>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "cli/commands.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/nonlinear/cubature.h"

namespace shellsound {

namespace {
struct CubatureArgs {
  std::string modes_path, out_path;
  int modes = 0, derivatives = 0;
  std::vector<double> deflection = {0.1, 3.0};
  CubatureOptions options;
};

void run_cubature(const CubatureArgs& a) {
  require_writable_output(a.out_path);
  if (a.modes < 0) throw InputError("--modes " + std::to_string(a.modes) + ": must be >= 0", "give r, or 0 for all modes");
  CubatureOptions o = a.options;
  o.deflection_min = a.deflection[0];
  o.deflection_max = a.deflection[1];
  const ModalModel model = read_modal_model(a.modes_path);
  if (a.derivatives < 0) throw InputError("--derivatives must be >= 0", "give K (modal derivatives of the first K modes) or 0");
  const ReducedBasis basis = cubature_basis(model, a.modes, a.derivatives);
  spdlog::info("{}: {} triangles, r = {} modes; training on {} poses (peak deflection {}..{} h)", a.modes_path,
               model.mesh.num_triangles(), basis.dimension(), o.poses, o.deflection_min, o.deflection_max);
  CubatureReport report;
  CubatureRule rule = train_cubature(model, basis, o, &report);
  rule.derivative_source_modes = a.derivatives;
  write_cubature(rule, a.out_path);
  std::printf("points  training error\n");
  // The history, thinned to about 20 rows.
  const size_t n = rule.history_points.size(), step = n > 20 ? (n + 19) / 20 : 1;
  for (size_t k = 0; k < n; k += step) std::printf("%6d  %.4f\n", rule.history_points[k], rule.history_error[k]);
  if (n && (n - 1) % step) std::printf("%6d  %.4f\n", rule.history_points[n - 1], rule.history_error[n - 1]);
  std::printf("stopped: %s after %d greedy steps\n", report.stop_reason.c_str(), report.greedy_steps);
  std::printf("r = %d, C = %d points: training error %.4f, held-out %.4f (x1 magnitude), %.4f (x2)\n", rule.num_modes,
              rule.num_points(), rule.training_error, rule.holdout_error, rule.holdout_error_2x);
  std::printf("time: poses + exact forces %.1f s, selection %.1f s, held-out %.1f s, total %.1f s\n",
              report.pose_seconds, report.selection_seconds, report.holdout_seconds, rule.training_seconds);
  std::printf("wrote %s\n", a.out_path.c_str());
}
}  // namespace

void add_cubature_command(CLI::App& app) {
  auto a = std::make_shared<CubatureArgs>();
  auto* cmd = app.add_subcommand("cubature", "Optimized cubature (greedy NNLS) of the reduced nonlinear shell forces "
                                             "-> *.cubature.h5");
  cmd->add_option("modes", a->modes_path, "modal model (*.modes.h5, thin shell, mid-edge bending)")->required();
  cmd->add_option("-o,--output", a->out_path, "output cubature file (*.cubature.h5)")->required();
  cmd->add_option("--tolerance", a->options.tolerance, "stop at this training error (docs/theory.md §6.4)")
      ->capture_default_str();
  cmd->add_option("--max-points", a->options.max_points, "point budget")->capture_default_str();
  cmd->add_option("--modes", a->modes, "reduced basis: the first r modes (0: all)")->capture_default_str();
  cmd->add_option("--derivatives", a->derivatives,
                  "add the modal derivatives of the first K modes to the basis (in-plane motion; without them "
                  "the reduced shell locks and stiffens far too much: docs/validation.md, \"Backbone against the full-order reference\")")
      ->capture_default_str();
  cmd->add_option("--poses", a->options.poses, "training poses T")->capture_default_str();
  cmd->add_option("--holdout-poses", a->options.holdout_poses, "held-out poses per magnitude")->capture_default_str();
  cmd->add_option("--candidates", a->options.candidates, "random candidates scored per greedy step")
      ->capture_default_str();
  cmd->add_option("--deflection", a->deflection, "peak vertex deflection range of the poses, in thicknesses h")
      ->expected(2)
      ->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "random seed (poses and candidates)")->capture_default_str();
  cmd->final_callback([a]() { run_cubature(*a); });
}

}  // namespace shellsound
