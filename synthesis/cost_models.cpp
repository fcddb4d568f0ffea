#include "synthesis/cost_models.h"

#include <algorithm>
#include <cmath>

namespace shellsound {

// ---- rough cost models for the plan (measured on the 2-core machine, docs/performance.md, "Scenes and the planner's estimates") ----
double estimate_mesh_seconds(int triangles) { return 0.2 + 6e-5 * triangles; }

// The default can (20k triangles, ~60k unknowns): 50 modes in 19 s.
double estimate_modes_seconds(int triangles, int modes, bool solid) {
  const double t = 19.0 * std::pow(std::max(triangles, 500) / 20000.0, 1.15) * std::pow(std::max(modes, 10) / 50.0, 0.6);
  return solid ? 10 * t : t;
}

// 0.5 s plus 0.1 s per second of scene: a round figure (docs/performance.md records no drop timing).
double estimate_drop_seconds(double duration_s) { return 0.5 + 0.1 * duration_s; }

// Modal derivatives (synthesis/nonlinear/modal_derivatives.h): a factorization, then per derivative vector
// four passes of the element kernel (its right-hand side) and one solve; default can (20k
// triangles, 2026-12-15, load 1.2-2): 55 vectors in a few seconds, about 2 s + 0.07 s per vector.
// The cubature stage computes them, and synthesis again (attach_nonlinear_remainder rebuilds the
// basis the rule was trained on).
double estimate_derivative_seconds(int triangles, int vectors) { return (2.0 + 0.07 * vectors) * (triangles / 20000.0); }

// Cubature: the derivatives, then training, which grows with the basis size and the point budget
// (default can, 300 points, 120 poses: basis 34 in 1.7 s, 60 in 5.1 s, 79 in 11.2 s).
double estimate_cubature_seconds(int triangles, int basis, int vectors, int points) {
  return 3.0 + estimate_derivative_seconds(triangles, vectors) +
         6e-6 * double(basis) * basis * points * std::pow(triangles / 20000.0, 0.3);
}

double estimate_map_seconds(bool closed) { return closed ? 30.0 : 120.0; }

// The remainder's cubature costs about 2e-8 s per basis column and point per sample, and the
// cubature at tolerance 0.1 keeps about basis + 20 points (default can: 48 for basis 34, 83 for 60,
// 101 for 79), at most `max_points`.
double estimate_nonlinear_seconds_per_sample(int basis, int max_points) {
  return 2e-8 * basis * std::min(max_points, basis + 20);
}

// Linear: about 1e9 mode-samples per second (AVX2); nonlinear: estimate_nonlinear_seconds_per_sample
// per sample (synthesis also rebuilds the derivatives, estimate_derivative_seconds, counted apart).
double estimate_synthesis_seconds(int modes, double audio_seconds, int channels, int sample_rate, double nonlinear_cost) {
  return channels * modes * audio_seconds * sample_rate / 1e9 + nonlinear_cost * audio_seconds * sample_rate;
}

}  // namespace shellsound
