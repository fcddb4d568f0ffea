// Map-making benchmark (issue 3, the can to 5 kHz): the two costs of turning a mode's outgoing
// expansion into an FFAT map, at the size of the can's 5 kHz modes (degree N = 48, 18 radii,
// a 257×512 grid, M up to 16 terms), against the way session 9 did them, in the same process:
//   sampling   p(R_i, θ_t, φ_f) = Σ_nm c_nm h_n(kR_i) Y_nm(θ_t, φ_f)
//     baseline: a dense [D, (N+1)²] matrix of harmonics, each by its own O(n) recurrence
//               (real_spherical_harmonic), times the complex coefficients on a complex cast;
//     now:      harmonic_sum_on_grid (one-pass Legendre tables, separation in φ, real products);
//   choosing M  leave-one-radius-out prediction for M = 1..16
//     baseline: fit_ffat without each radius over all directions, then predict it;
//     now:      ffat_leave_one_out_misfits (one QR of the samples, then fits on nR columns).
// Wall seconds (the products use OpenBLAS's threads), the median of `repeats` runs, and the
// largest difference between the two results. The baseline's dense matrix is 2.5 GB at 257×512
// (5 GB more for its complex copy): pass a smaller grid on a busy machine.
//   ./build/benchmarks/bench_ffat_map_making [ntheta=257] [repeats=3]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "acoustics/ffat_fit.h"
#include "acoustics/ffat_map.h"
#include "acoustics/spherical_functions.h"
#include "benchmarks/bench_util.h"

using namespace shellsound;
using namespace shellsound::acoustics;
using bench::loadavg;
using bench::median;
using cplx = std::complex<double>;

namespace {

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <class F>
double median_seconds(int repeats, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = wall_seconds();
    f();
    t.push_back(wall_seconds() - t0);
  }
  return median(t);
}

// Session 9's sampling: Y(d, q) by real_spherical_harmonic one harmonic at a time.
Eigen::MatrixXcd dense_per_harmonic(const Eigen::MatrixXcd& B, int n_max, const std::vector<double>& theta,
                                    const std::vector<double>& phi) {
  Eigen::MatrixXd Y(Eigen::Index(theta.size() * phi.size()), B.rows());
  for (size_t t = 0; t < theta.size(); ++t)
    for (size_t f = 0; f < phi.size(); ++f)
      for (int n = 0, q = 0; n <= n_max; ++n)
        for (int m = -n; m <= n; ++m, ++q)
          Y(Eigen::Index(t * phi.size() + f), q) = real_spherical_harmonic(n, m, theta[t], phi[f]);
  return (Y.cast<cplx>() * B).transpose();
}

// Session 9's leave-one-out: a fit without each radius, over every direction; the largest misfit.
double loo_by_refitting(double k, const std::vector<double>& radii, const Eigen::MatrixXcd& p, int M) {
  const int nr = int(radii.size());
  double misfit = 0;
  for (int out = 0; out < nr; ++out) {
    std::vector<double> r;
    Eigen::MatrixXcd rest(nr - 1, p.cols());
    for (int i = 0, row = 0; i < nr; ++i)
      if (i != out) {
        r.push_back(radii[size_t(i)]);
        rest.row(row++) = p.row(i);
      }
    const FfatFit fit = fit_ffat(k, r, rest, M);
    Eigen::RowVectorXcd predicted = Eigen::RowVectorXcd::Zero(p.cols());
    for (int j = 0; j < M; ++j) predicted += fit.psi.row(j) * std::pow(1 / (k * radii[size_t(out)]), j);
    predicted *= spherical_hankel1(0, k * radii[size_t(out)]);
    misfit = std::max(misfit, (predicted - p.row(out)).norm() / p.row(out).norm());
  }
  return misfit;
}

double relative_difference(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace

int main(int argc, char** argv) {
  const int ntheta = argc > 1 ? std::atoi(argv[1]) : 257, repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const int nphi = 2 * (ntheta - 1), N = 48, nr = 18, max_terms = 16;
  // The can's 5 kHz modes: a = 0.128 m, k = 91.5 1/m, radii 1.25a..(the map's outer radius).
  const double a = 0.128, k = 2 * M_PI * 4985.0 / 343.0;
  std::vector<double> radii;
  for (int i = 0; i < nr; ++i) radii.push_back(1.25 * a * std::pow(8.0, double(i) / (nr - 1)));
  // c_nm: degree n at 1.25a about 10^(−n/6) of degree 0 (degree 48 at 1e-8), a near field rich in
  // high degrees, as a weakly radiating mode's is, that more terms hold better and better.
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const std::vector<cplx> h_in = spherical_hankel1_upto(N, k * radii[0]);
  std::vector<cplx> c;
  for (int n = 0; n <= N; ++n)
    for (int m = -n; m <= n; ++m)
      c.push_back(std::pow(10.0, -n / 6.0) * cplx(normal(rng), normal(rng)) / std::abs(h_in[size_t(n)]));
  Eigen::MatrixXcd B((N + 1) * (N + 1), nr);
  for (int i = 0; i < nr; ++i) {
    const std::vector<cplx> h = spherical_hankel1_upto(N, k * radii[size_t(i)]);
    for (int n = 0, q = 0; n <= N; ++n)
      for (int m = -n; m <= n; ++m, ++q) B(q, i) = c[size_t(q)] * h[size_t(n)];
  }
  const std::vector<double> theta = ffat_theta_grid(ntheta), phi = ffat_phi_grid(nphi);
  std::printf("map making at N = %d, %d radii, grid %dx%d (%d directions), M = 1..%d; load %s\n", N, nr, ntheta, nphi,
              ntheta * nphi, max_terms, loadavg().c_str());

  Eigen::MatrixXcd old_p, new_p;
  const double t_old_sampling = median_seconds(repeats, [&] { old_p = dense_per_harmonic(B, N, theta, phi); });
  const double t_new_sampling = median_seconds(repeats, [&] { new_p = harmonic_sum_on_grid(B, N, theta, phi); });
  std::printf("sampling:    per-harmonic dense %8.2f s, separable %8.3f s: %6.1fx; largest difference %.1e\n",
              t_old_sampling, t_new_sampling, t_old_sampling / t_new_sampling, relative_difference(new_p, old_p));
  old_p.resize(0, 0);

  std::vector<double> old_loo(static_cast<size_t>(max_terms)), new_loo;
  const double t_old_loo = median_seconds(repeats, [&] {
    for (int M = 1; M <= max_terms; ++M) old_loo[size_t(M - 1)] = loo_by_refitting(k, radii, new_p, M);
  });
  const double t_new_loo = median_seconds(repeats, [&] { new_loo = ffat_leave_one_out_misfits(k, radii, new_p, max_terms); });
  double worst = 0;
  for (int M = 1; M <= max_terms; ++M)
    worst = std::max(worst, std::abs(new_loo[size_t(M - 1)] / old_loo[size_t(M - 1)] - 1));
  std::printf("choosing M:  refitting %8.2f s, reduced samples %8.3f s: %6.1fx; misfits differ by %.1e (relative)\n",
              t_old_loo, t_new_loo, t_old_loo / t_new_loo, worst);
  std::printf("leave-one-out misfit per M:");
  for (int M = 1; M <= max_terms; ++M) std::printf(" %d: %.2e", M, new_loo[size_t(M - 1)]);
  std::printf("\n");
  std::printf("load after: %s\n", loadavg().c_str());
  return 0;
}
