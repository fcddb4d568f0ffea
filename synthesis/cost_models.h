#pragma once
// The planner's cost models: about how many seconds each stage takes, from the sizes the plan
// knows (triangles, modes, basis, points, samples). Rough fits on the 2-core reference machine,
// not measurements per object (docs/performance.md, "Scenes and the planner's estimates"); each
// says what it was fitted on in cost_models.cpp.

namespace shellsound {

// Meshing a generated shape, or reading and checking a mesh file.
double estimate_mesh_seconds(int triangles);
// The eigen-solve for `modes` modes of a surface of `triangles` triangles (a solid: its tetrahedra).
double estimate_modes_seconds(int triangles, int modes, bool solid);
// Bullet's drop over a scene of `duration_s` seconds.
double estimate_drop_seconds(double duration_s);
// The modal derivatives: `vectors` derivative vectors on `triangles` triangles.
double estimate_derivative_seconds(int triangles, int vectors);
// The cubature stage: the derivatives, then training a rule of at most `points` points for a
// reduced basis of `basis` columns (`vectors` of them derivatives).
double estimate_cubature_seconds(int triangles, int basis, int vectors, int points);
// FFAT maps, per mode.
double estimate_map_seconds(bool closed);
// The reduced nonlinear remainder through its cubature, per output sample.
double estimate_nonlinear_seconds_per_sample(int basis, int max_points);
// Synthesis: `modes` linear oscillators into `channels` channels, plus `nonlinear_cost` seconds per
// sample (estimate_nonlinear_seconds_per_sample, summed over the nonlinear objects).
double estimate_synthesis_seconds(int modes, double audio_seconds, int channels, int sample_rate, double nonlinear_cost);

}  // namespace shellsound
