// Cubature benchmark (issue 4, "Performance"): the reduced nonlinear remainder force by cubature
// against the exact reduced force (u = U q over all dofs, every element's kernel, Uᵀ g) with the
// same element and gather/scatter kernels, in the same process, one thread, double (and float32
// rows). Prints the thread CPU time per evaluation (median and fastest of batches), the ratio, the implied compute per second of audio at 44.1 kHz (one
// evaluation per sample), the cubature's per-point data size, and the force error at a pose.
//   ./build/benchmarks/bench_cubature can.modes.h5 [can.cubature.h5 | C=800] [r=200] [seconds=3]
// Without a cubature file, C elements are drawn at random with weight E/C: the cost of an
// evaluation depends on C and r only, not on which elements are chosen.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <ctime>
#include <vector>

#include "common/log.h"
#include "modal/modal_model.h"
#include "synthesis/nonlinear/cubature.h"
#include "synthesis/nonlinear/element_kernel.h"
#include "synthesis/nonlinear/nonlinear_synthesis.h"
#include "synthesis/nonlinear/reduced_forces.h"
#include "benchmarks/bench_util.h"

using namespace shellsound;
using bench::loadavg;
using bench::median;

// This thread's CPU seconds: on a shared machine, time spent descheduled does not count (cache
// and memory-bandwidth contention still do).
static double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// CPU seconds per call of f over batches filling about `budget` seconds: the median batch, and
// in `best_seen` the fastest batch.
static double best_seen = 0;
template <class F>
static double time_per_call(F&& f, double budget) {
  f();  // warm caches
  const double t0 = cpu_seconds();
  f();
  const double once = std::max(1e-7, cpu_seconds() - t0);
  const int per_batch = std::max(1, int(0.1 * budget / once));
  std::vector<double> batches;
  const double start = cpu_seconds();
  while (batches.size() < 5 || cpu_seconds() - start < budget) {
    const double b0 = cpu_seconds();
    for (int i = 0; i < per_batch; ++i) f();
    batches.push_back((cpu_seconds() - b0) / per_batch);
    if (batches.size() >= 200) break;
  }
  best_seen = *std::min_element(batches.begin(), batches.end());
  return median(batches);
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL.modes.h5 [FILE.cubature.h5 | C=800] [r=200] [seconds=3]\n", argv[0]);
    return 2;
  }
  set_log_level("warn");
  const ModalModel model = read_modal_model(argv[1]);
  const std::string second = argc > 2 ? argv[2] : "800";
  const bool from_file = second.size() > 3 && second.substr(second.size() - 3) == ".h5";
  CubatureRule rule;
  int r = argc > 3 ? std::atoi(argv[3]) : 200;
  if (from_file) {
    rule = read_cubature(second, model);
    r = rule.num_modes;
  }
  r = std::min(r, model.num_modes());
  const double budget = argc > 4 ? std::atof(argv[4]) : 3.0;
  const ReducedBasis basis = modal_basis(model, r);
  const int E = model.mesh.num_triangles();
  if (!from_file) {
    const int C = std::min(E, std::atoi(second.c_str()));
    std::vector<int> all(size_t(E), 0);
    for (int e = 0; e < E; ++e) all[size_t(e)] = e;
    std::mt19937 rng(1);
    std::shuffle(all.begin(), all.end(), rng);
    rule.elements.assign(all.begin(), all.begin() + C);
    rule.weights.assign(size_t(C), double(E) / C);
    rule.num_modes = r;
    rule.mode_index = basis.mode_index;
  }
  const int C = rule.num_points();
  std::printf("model %s: %d triangles, r = %d, C = %d (%s); load %s\n", argv[1], E, r, C,
              from_file ? "trained rule" : "random elements", loadavg().c_str());

  const auto exact = make_exact_remainder(model, basis);
  const auto cubature = make_cubature_remainder(model, basis, rule);
  const auto cubature32 = make_cubature_remainder(model, basis, rule, CubatureStorage::float32);
  // A pose with peak deflection about h (docs/theory.md §6.2 scaling).
  const Eigen::MatrixXd Q = sample_training_poses(model, basis, 1, model.material.thickness,
                                                  model.material.thickness, 7);
  const Eigen::VectorXd q = Q.col(0);
  Eigen::VectorXd fe, fc;
  double sink = 0;
  const double t_exact = time_per_call([&] { sink += exact->evaluate(q, &fe); }, budget);
  const double b_exact = best_seen;
  const double t_cub = time_per_call([&] { sink += cubature->evaluate(q, &fc); }, budget);
  const double b_cub = best_seen;
  Eigen::VectorXd f32;
  const double t_cub32 = time_per_call([&] { sink += cubature32->evaluate(q, &f32); }, budget);
  const double b_cub32 = best_seen;
  int rows = 0;
  std::vector<int> used;
  {
    const ShellRemainderKernel kernel(model);
    // The stored rows: slots 3..20 (the first vertex's rows are subtracted from the other
    // vertices' and not stored, synthesis/nonlinear/cubature_remainder.cpp).
    for (int e : rule.elements)
      for (int i = 3; i < 21; ++i)
        if (kernel.element_dofs(e)[size_t(i)] >= 0) ++rows, used.push_back(kernel.element_dofs(e)[size_t(i)]);
  }
  std::sort(used.begin(), used.end());
  const long distinct = long(std::unique(used.begin(), used.end()) - used.begin());
  const double arena_mb = double(rows) * r * 8 / 1e6;
  const double arena32_mb = double(rows) * ((r + 15) / 16 * 16) * 4 / 1e6;  // rows padded to 64-byte lines
  const double rest_mb = double(C) * sizeof(ShellElementRest) / 1e6;
  std::printf("fastest batches: exact %.3f ms, cubature %.3f ms (float64), %.3f ms (float32): ratios %.1f x, %.1f x\n",
              1e3 * b_exact, 1e3 * b_cub, 1e3 * b_cub32, b_exact / b_cub, b_exact / b_cub32);
  std::printf("medians:\n");
  std::printf("exact reduced force     %9.3f ms per evaluation\n", 1e3 * t_exact);
  std::printf("cubature force          %9.3f ms per evaluation  (%.1f us per point)\n", 1e3 * t_cub,
              1e6 * t_cub / std::max(1, C));
  std::printf("cubature force, float32 %9.3f ms per evaluation  (%.1f us per point)\n", 1e3 * t_cub32,
              1e6 * t_cub32 / std::max(1, C));
  std::printf("ratio exact / cubature  %9.1f x (float64 rows), %.1f x (float32 rows)\n", t_exact / t_cub,
              t_exact / t_cub32);
  std::printf("at 44.1 kHz             %9.2f s (float64), %.2f s (float32) of compute per second of audio "
              "(remainder force alone)\n",
              t_cub * 44100, t_cub32 * 44100);
  std::printf("cubature data           %9.2f MB of U rows in float64 (%d rows x r), %.2f MB in float32, + %.2f MB "
              "rest data\n",
              arena_mb, rows, arena32_mb, rest_mb);
  std::printf("                          %ld of the %d rows are distinct dofs (points sharing vertices or edges)\n",
              distinct, rows);
  std::printf("float32 vs float64 rows: relative force difference %.2e\n", (f32 - fc).norm() / fc.norm());
  std::printf("force error at a pose of peak deflection h: %.4f (relative, vs exact)\n", (fc - fe).norm() / fe.norm());
  // End to end: nonlinear synthesis (the two-pole recursion of every mode, the remainder, the
  // listener sum) of a hit whose modal amplitudes are the pose above (peak deflection about h),
  // 0.1 s at 44.1 kHz, float32 rows (the synthesis default) and float64 rows.
  ModalOscillators osc;
  osc.lambda = basis.eigenvalues;
  osc.damping = (model.material.mass_damping + model.material.stiffness_damping * osc.lambda.array()).matrix();
  osc.sample_rate = 44100;
  ModalImpulse hit;
  hit.modal = (osc.lambda.array().sqrt() * q.array()).matrix();
  const Eigen::VectorXcd transfer = Eigen::VectorXcd::Ones(r);
  const int samples = 4410;
  for (const auto* rem : {cubature32.get(), cubature.get()}) {
    const double t0 = cpu_seconds();
    const auto res = synthesize_nonlinear(
        osc, {hit}, transfer, samples,
        [rem](const Eigen::VectorXd& x, Eigen::VectorXd* f) { return rem->evaluate(x, f); });
    const double per_audio_second = (cpu_seconds() - t0) / (samples / 44100.0);
    std::printf("nonlinear synthesis (%s rows): %.2f s of compute per second of audio (%d sub-step(s), V/E %.3f)\n",
                rem == cubature32.get() ? "float32" : "float64", per_audio_second, res.substeps,
                res.max_remainder_energy / res.input_energy);
  }
  return sink == 12345.678 ? 1 : 0;  // keeps the evaluations from being optimized away
}
