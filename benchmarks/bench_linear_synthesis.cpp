// Linear modal synthesis benchmark (synthesis-core issue: 500 modes >= 300x faster than real
// time, one core). 500 modes between 40 Hz and 20 kHz with light damping, 10 s of audio at 44.1
// kHz struck by 20 impulses, rendered by the two-pole kernel (AVX2 clone where the CPU has it) and
// by a per-mode complex one-pole recursion s <- z s, y += Re s (the textbook form) in the same
// process. Prints the median of the repetitions, the real-time factors, their ratio and the load.
//   ./build/benchmarks/bench_linear_synthesis [modes=500] [seconds=10] [repetitions=5]
#include <algorithm>
#include <chrono>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "synthesis/modal_synthesis.h"
#include "benchmarks/bench_util.h"

using namespace shellsound;
using bench::loadavg;
using bench::median;

static double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The baseline: one complex multiply per mode and sample, impulses added at the nearest sample.
static std::vector<double> one_pole_baseline(const ModalOscillators& o, const std::vector<ModalImpulse>& imp,
                                             const Eigen::VectorXcd& c, int n) {
  const int r = int(o.lambda.size());
  const double h = 1.0 / o.sample_rate;
  std::vector<std::complex<double>> z(r), s(r, 0.0), mu(r);
  for (int i = 0; i < r; ++i) {
    const double wd = std::sqrt(o.lambda[i] - 0.25 * o.damping[i] * o.damping[i]);
    mu[i] = {-0.5 * o.damping[i], -wd};
    z[i] = std::exp(mu[i] * h);
  }
  std::vector<double> out(n, 0.0);
  size_t next = 0;
  for (int k = 0; k < n; ++k) {
    while (next < imp.size() && imp[next].time <= k * h) {
      for (int i = 0; i < r; ++i) s[i] += c[i] * std::complex<double>(0, imp[next].modal[i] / -mu[i].imag());
      ++next;
    }
    double y = 0;
    for (int i = 0; i < r; ++i) {
      y += s[i].real();
      s[i] *= z[i];
    }
    out[k] = y;
  }
  return out;
}

int main(int argc, char** argv) {
  const int r = argc > 1 ? std::atoi(argv[1]) : 500;
  const double seconds = argc > 2 ? std::atof(argv[2]) : 10.0;
  const int reps = argc > 3 ? std::atoi(argv[3]) : 5;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> f(40, 20000), xi(1e-4, 1e-2);
  std::normal_distribution<double> g;
  ModalOscillators o;
  o.sample_rate = 44100;
  o.lambda.resize(r);
  o.damping.resize(r);
  for (int i = 0; i < r; ++i) {
    const double w = 2 * M_PI * f(rng);
    o.lambda[i] = w * w;
    o.damping[i] = 2 * xi(rng) * w;
  }
  std::vector<ModalImpulse> imp(20);
  for (int j = 0; j < 20; ++j) {
    imp[j].time = seconds * j / 20.0;
    imp[j].modal = Eigen::VectorXd::NullaryExpr(r, [&]() { return g(rng); });
  }
  const Eigen::VectorXcd c = Eigen::VectorXcd::NullaryExpr(r, [&]() { return std::complex<double>(g(rng), g(rng)); });
  const int n = int(seconds * o.sample_rate);
  std::vector<double> t_fast, t_base;
  double check = 0;
  for (int k = 0; k < reps; ++k) {
    double t0 = now();
    const auto a = synthesize_linear(o, imp, c, n);
    t_fast.push_back(now() - t0);
    t0 = now();
    const auto b = [&] {
      const FlushDenormals same_rules;  // the baseline gets the same subnormal handling
      return one_pole_baseline(o, imp, c, n);
    }();
    t_base.push_back(now() - t0);
    check += a[n / 2] + b[n / 2];
  }
  const double tf = median(t_fast), tb = median(t_base);
  std::printf("linear synthesis, %d modes, %.1f s of audio at 44.1 kHz, median of %d (load %s)\n", r, seconds, reps,
              loadavg().c_str());
  std::printf("  two-pole kernel:   %.4f s  (%.0fx real time)\n", tf, seconds / tf);
  std::printf("  one-pole baseline: %.4f s  (%.0fx real time)\n", tb, seconds / tb);
  std::printf("  ratio baseline / kernel: %.2f   (checksum %.3g)\n", tb / tf, check);
  return 0;
}
