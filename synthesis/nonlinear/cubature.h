#pragma once
// Optimized cubature for the reduced nonlinear remainder (An, Kim, James 2008; docs/theory.md §6):
// training poses (§6.2), greedy selection with Lawson–Hanson NNLS (§6.3), the error metric
// (§6.4), and the `*.cubature.h5` file (docs/file-formats.md#cubatureh5-a-cubature-rule).
//
// What is trained is the remainder force of synthesis/nonlinear/reduced_forces.h,
//   f(q) = Σ_e U_eᵀ (g_e(U_e q) − K_e U_e q) ≈ Σ_{e∈S} w_e U_eᵀ (...),  w_e ≥ 0,
// so the linear part Λq stays exact whatever the cubature error.
//
//   shellsound cubature can.modes.h5 -o can.cubature.h5 --tolerance 0.05 --max-points 800 --modes 200
#include <string>
#include <vector>

#include "modal/modal_model.h"
#include "synthesis/nonlinear/reduced_forces.h"

namespace shellsound {

struct CubatureOptions {
  double tolerance = 0.05;  // stop when the training error ε (§6.4) is at or below this
  int max_points = 1000;    // point budget (stop when this many points carry weight)
  int poses = 200;  // training poses T; Cubica's 100 generalizes worse (default can, r = 50: held-out 1.43x vs 1.24x training)
  int holdout_poses = 50;   // held-out poses, at the training magnitude and at twice it
  int candidates = 100;     // |C|: random unused elements scored per greedy step
  // Peak vertex deflection of the poses, in shell thicknesses h: log-uniform in [min, max].
  double deflection_min = 0.1, deflection_max = 3.0;
  unsigned long long seed = 1;
  bool progress = true;
};

struct CubatureReport {
  double pose_seconds = 0;       // sampling poses + exact remainder on the training poses
  double selection_seconds = 0;  // greedy NNLS
  double holdout_seconds = 0;
  int greedy_steps = 0;
  std::string stop_reason;  // "tolerance", "point budget", "no candidate improves", "candidates exhausted"
};

// The training poses of §6.2: q_i = c·√λ_1/(4√λ_i)·ξ_i, ξ ~ N(0,1) (zero or negative λ replaced
// by the first positive one), each pose scaled so that its peak vertex deflection
// max_v |(U q)_v| is log-uniform (stratified) in [d_min, d_max] metres. Columns are poses.
Eigen::MatrixXd sample_training_poses(const ModalModel& model, const ReducedBasis& basis, int count, double d_min,
                                      double d_max, unsigned long long seed);

// ε = sqrt(1/T Σ_t |f_t − f̃_t|² / |f_t|²) of `approx` against `exact` on the poses (columns).
double cubature_error(const ReducedRemainder& exact, const ReducedRemainder& approx, const Eigen::MatrixXd& poses);

// Trains a rule for `basis` (built from `model`), with errors on held-out poses filled in.
CubatureRule train_cubature(const ModalModel& model, const ReducedBasis& basis, const CubatureOptions& options,
                            CubatureReport* report = nullptr);

// Writes the rule atomically (temporary name, then rename).
void write_cubature(const CubatureRule& rule, const std::string& path);
// Reads a *.cubature.h5 file and checks it against its schema (not against a model).
CubatureRule read_cubature(const std::string& path);
// Reads it and checks that it belongs to `model` (source_modes_sha256), that its elements are in
// range and its weights non-negative, its modes within the model's. Throws InputError naming the
// file, the field and the fix.
CubatureRule read_cubature(const std::string& path, const ModalModel& model);

// A few lines for `shellsound info`.
std::string cubature_summary(const CubatureRule& rule);

}  // namespace shellsound
