// FFAT maps (docs/theory.md §2): the least-squares fit on exact multipole fields, the angular map and
// its evaluation, the `*.ffat.h5` file (round trip, schema checks) and `shellsound ffat-eval`.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "acoustics/analytic_radiators.h"
#include "acoustics/ffat_eval.h"
#include "acoustics/ffat_fit.h"
#include "acoustics/ffat_map.h"
#include "acoustics/spherical_functions.h"
#include "common/error.h"
#include "common/h5.h"

namespace fs = std::filesystem;
using namespace shellsound;
using namespace shellsound::acoustics;
using cd = std::complex<double>;

namespace {

constexpr double kPi = 3.14159265358979323846264338327950288;
const cd I(0.0, 1.0);

std::vector<double> geometric_radii(double r0, double ratio, int count) {
  std::vector<double> r;
  for (int i = 0; i < count; ++i) r.push_back(r0 * std::pow(ratio, i));
  return r;
}

// Exact samples [nR, D] of a sphere's field at the grid directions about its centre.
Eigen::MatrixXcd sample(const SphereRadiator& s, const Medium& air, double omega, const std::vector<double>& radii,
                        const std::vector<Eigen::Vector3d>& dirs) {
  Eigen::MatrixXcd p(Eigen::Index(radii.size()), Eigen::Index(dirs.size()));
  for (size_t i = 0; i < radii.size(); ++i)
    for (size_t d = 0; d < dirs.size(); ++d)
      p(Eigen::Index(i), Eigen::Index(d)) = exact_pressure(s, air, omega, s.center + radii[i] * dirs[d]);
  return p;
}

// A fresh path in the test's temporary directory, removed with the fixture.
class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shellsound_ffat_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// One mode's map filled from an exact sphere (Ψ_j of docs/theory.md §2.3 at the nodes).
FfatModeMap exact_map(const SphereRadiator& s, const Medium& air, double omega, int ntheta, int nphi, int terms) {
  FfatModeMap m;
  m.frequency_hz = omega / (2 * kPi);
  m.wavenumber = omega / air.sound_speed;
  m.theta = ffat_theta_grid(ntheta);
  m.phi = ffat_phi_grid(nphi);
  for (int j = 1; j <= terms; ++j) {
    Eigen::MatrixXcd psi(ntheta, nphi);
    for (int i = 0; i < ntheta; ++i)
      for (int l = 0; l < nphi; ++l) psi(i, l) = exact_psi(s, air, omega, j, m.theta[size_t(i)], m.phi[size_t(l)]);
    m.psi.push_back(psi);
  }
  m.radii = geometric_radii(2 * s.radius, 1.5, terms + 2);
  m.fit_residual = 1e-14;
  m.fit_condition = 5.0;
  m.solve_seconds = 1.25;
  m.unknowns = 18900;
  return m;
}

Eigen::Vector3d direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Expects InputError whose message contains every one of `needles`.
void expect_input_error(const std::function<void()>& f, const std::vector<std::string>& needles) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown (expected one mentioning '" << needles.front() << "')";
  } catch (const InputError& e) {
    const std::string all = std::string(e.what()) + " | " + e.problem() + " | " + e.fix();
    for (const std::string& n : needles) EXPECT_NE(all.find(n), std::string::npos) << "'" << n << "' not in: " << all;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The fit (docs/theory.md §2.4) on exact fields (§2.3)
// ---------------------------------------------------------------------------------------------

TEST(FfatFit, PulsatingSphereOneTermIsExact) {
  const Medium air;
  SphereRadiator s;
  s.radius = 0.1, s.center = {0.05, -0.02, 0.1};
  const double omega = 2.0 / s.radius * air.sound_speed, k = omega / air.sound_speed;  // ka = 2
  const auto dirs = ffat_grid_directions(5, 8);
  const auto radii = geometric_radii(2 * s.radius, 1.5, 3);
  const Eigen::MatrixXcd p = sample(s, air, omega, radii, dirs);
  const FfatFit fit = fit_ffat(k, radii, p, 1);
  ASSERT_EQ(fit.psi.rows(), 1);
  ASSERT_EQ(fit.psi.cols(), Eigen::Index(dirs.size()));
  const cd want = exact_psi(s, air, omega, 1, 0.0, 0.0);
  for (Eigen::Index d = 0; d < fit.psi.cols(); ++d) EXPECT_LT(std::abs(fit.psi(0, d) - want), 1e-12 * std::abs(want));
  EXPECT_LT(fit.relative_residual, 1e-13);
  EXPECT_LT(fit.direction_residual, 1e-13);
  EXPECT_NEAR(fit.condition, 1.0, 1e-12);
}

TEST(FfatFit, OscillatingSphereSecondTermIsITimesTheFirst) {
  const Medium air;
  SphereRadiator s;
  s.n = 1, s.m = 0, s.radius = 0.08;
  const double omega = 1.3 / s.radius * air.sound_speed, k = omega / air.sound_speed;
  const int nt = 7, np = 6;
  const auto dirs = ffat_grid_directions(nt, np);
  const auto radii = geometric_radii(1.5 * s.radius, 1.4, 4);
  const FfatFit fit = fit_ffat(k, radii, sample(s, air, omega, radii, dirs), 2);
  const auto theta = ffat_theta_grid(nt);
  for (int i = 0; i < nt; ++i)
    for (int l = 0; l < np; ++l) {
      const Eigen::Index d = i * np + l;
      const cd psi1 = exact_psi(s, air, omega, 1, theta[size_t(i)], 0.0);
      if (std::fabs(std::cos(theta[size_t(i)])) > 0.1) {
        EXPECT_LT(std::abs(fit.psi(1, d) / fit.psi(0, d) - I), 1e-10) << i << " " << l;
        EXPECT_LT(std::abs(fit.psi(0, d) - psi1), 1e-11 * std::abs(psi1));
      } else {
        EXPECT_LT(std::abs(fit.psi(0, d)), 1e-12 * std::abs(exact_psi(s, air, omega, 1, 0.0, 0.0)));  // equator null
      }
    }
  EXPECT_LT(fit.relative_residual, 1e-13);
}

TEST(FfatFit, OrderThreeSphereNeedsFourTerms) {
  const Medium air;
  SphereRadiator s;
  s.n = 3, s.m = 2, s.radius = 0.1, s.center = {0.0, 0.1, 0.0};
  const double omega = 0.9 / s.radius * air.sound_speed, k = omega / air.sound_speed;  // ka = 0.9 (§2.4)
  const int nt = 6, np = 8;
  const auto dirs = ffat_grid_directions(nt, np);
  const auto theta = ffat_theta_grid(nt), phi = ffat_phi_grid(np);

  // M = 4 with 5 radii is exact.
  const auto radii5 = geometric_radii(2 * s.radius, 1.5, 5);
  const Eigen::MatrixXcd p5 = sample(s, air, omega, radii5, dirs);
  const FfatFit fit4 = fit_ffat(k, radii5, p5, 4);
  for (int j = 1; j <= 4; ++j) {
    double scale = 0.0, err = 0.0;
    for (int i = 0; i < nt; ++i)
      for (int l = 0; l < np; ++l) {
        const cd want = exact_psi(s, air, omega, j, theta[size_t(i)], phi[size_t(l)]);
        scale = std::max(scale, std::abs(want));
        err = std::max(err, std::abs(fit4.psi(j - 1, i * np + l) - want));
      }
    ASSERT_GT(scale, 0.0) << j;
    EXPECT_LT(err, 1e-9 * scale) << "term " << j;
  }
  EXPECT_LT(fit4.relative_residual, 1e-12);
  // Its last term is the field's real Ψ_4: its contribution is not small.
  EXPECT_GT(extra_term_contribution(fit4, k, radii5, p5), 1e-2);

  // M = 5 (6 radii): the fifth term comes out at noise level.
  const auto radii6 = geometric_radii(2 * s.radius, 1.5, 6);
  const Eigen::MatrixXcd p6 = sample(s, air, omega, radii6, dirs);
  const FfatFit fit5 = fit_ffat(k, radii6, p6, 5);
  EXPECT_LT(extra_term_contribution(fit5, k, radii6, p6), 1e-10);
  EXPECT_LT(fit5.relative_residual, 1e-12);

  // M = 3 is biased (§2.4): a large residual.
  const FfatFit fit3 = fit_ffat(k, radii5, p5, 3);
  EXPECT_GT(fit3.relative_residual, 1e-3);
}

TEST(FfatFit, NearFieldWaveBeyondTheTermsDoesNotBiasTheFarField) {
  // ka = 0.1, n = 3, radii from 1.25a out to kR = 20 (the transfer's low-ka shells): the innermost
  // samples are 10^4 times the far-field term's size there. Add a degree-5 wave that M = 4 cannot
  // hold, 1e-3 of the field at the innermost radius (what FEM error leaves in an expansion) and
  // negligible in the far field. Weighted per radius, the fit keeps Ψ_1 to the contamination's
  // level (3.2e-4); unweighted in q it put the innermost radius's misfit into Ψ_1 (2.6e-2 here).
  const Medium air;
  SphereRadiator s3, s5;
  s3.n = 3, s3.m = 2, s3.radius = 0.1;
  s5.n = 5, s5.m = -1, s5.radius = 0.1;
  const double omega = 0.1 / s3.radius * air.sound_speed, k = omega / air.sound_speed;
  const int nt = 9, np = 16;
  const auto dirs = ffat_grid_directions(nt, np);
  const auto theta = ffat_theta_grid(nt), phi = ffat_phi_grid(np);
  const auto radii = geometric_radii(1.25 * s3.radius, std::pow(160.0, 1.0 / 7), 8);  // 1.25a .. 200a
  const Eigen::MatrixXcd p3 = sample(s3, air, omega, radii, dirs), p5 = sample(s5, air, omega, radii, dirs);
  const double eps = 1e-3 * p3.row(0).cwiseAbs().maxCoeff() / p5.row(0).cwiseAbs().maxCoeff();
  const FfatFit fit = fit_ffat(k, radii, p3 + eps * p5, 4);
  double scale = 0.0, err = 0.0;
  for (int i = 0; i < nt; ++i)
    for (int l = 0; l < np; ++l) {
      const cd want = exact_psi(s3, air, omega, 1, theta[size_t(i)], phi[size_t(l)]) +
                      eps * exact_psi(s5, air, omega, 1, theta[size_t(i)], phi[size_t(l)]);
      scale = std::max(scale, std::abs(want));
      err = std::max(err, std::abs(fit.psi(0, i * np + l) - want));
    }
  std::printf("far-field error with a 1e-3 degree-5 wave: %.2e (condition %.1f)\n", err / scale, fit.condition);
  EXPECT_LT(err, 1e-2 * scale);
  // At every radius the map errs no more than the wave it leaves out.
  for (size_t i = 0; i < radii.size(); ++i) {
    const double x = 1 / (k * radii[i]);
    double worst = 0;
    for (Eigen::Index d = 0; d < p3.cols(); ++d) {
      cd sum = 0;
      for (int j = 0; j < 4; ++j) sum += fit.psi(j, d) * std::pow(x, j);
      worst = std::max(worst, std::abs(spherical_hankel1(0, k * radii[i]) * sum - p3(Eigen::Index(i), d) -
                                       eps * p5(Eigen::Index(i), d)));
    }
    EXPECT_LT(worst, 2e-3 * p3.row(Eigen::Index(i)).cwiseAbs().maxCoeff()) << "radius " << i;
  }
}

// A weakly radiating mode is all high degree near the object: the transfer's multipole sampling
// gives a finite sum of outgoing waves of degree <= N, which N + 1 terms hold exactly
// (h_n(x) = h_0(x) Σ_{j<=n} b_nj x^{-j}). Degrees 0..12 of equal size at 1.25a, ka = 2.5, radii
// from 1.25a to 8a as the transfer spaces them: despite a condition number of 1e10 the fit holds
// the field to 1e-9 between and beyond the samples; with 4 terms (the standard preset's cap
// before) the innermost radius erred by more than the field (the can's modes above 1.5 kHz:
// fit residuals 0.26-0.84).
TEST(FfatFit, HighDegreeOutgoingFieldIsHeldByDegreePlusOneTerms) {
  const double k = 2.5, a = 1.0;  // lengths in units of a
  const int N = 12, D = 24;
  const double r_in = 1.25 * a, r_out = std::max(6.0 * a, 20.0 / k);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const std::vector<cd> h_in = spherical_hankel1_upto(N, k * r_in);
  std::vector<std::vector<cd>> c(D, std::vector<cd>(N + 1));
  for (auto& cd_row : c)
    for (int n = 0; n <= N; ++n) cd_row[size_t(n)] = cd(normal(rng), normal(rng)) / std::abs(h_in[size_t(n)]);
  auto field = [&](int d, double R) {
    const std::vector<cd> h = spherical_hankel1_upto(N, k * R);
    cd p = 0;
    for (int n = 0; n <= N; ++n) p += c[size_t(d)][size_t(n)] * h[size_t(n)];
    return p;
  };
  auto map_error = [&](const FfatFit& fit, double R) {
    const int M = int(fit.psi.rows());
    double err = 0, scale = 0;
    for (int d = 0; d < D; ++d) {
      cd sum = 0;
      for (int j = 0; j < M; ++j) sum += fit.psi(j, d) * std::pow(1 / (k * R), j);
      err = std::max(err, std::abs(spherical_hankel1(0, k * R) * sum - field(d, R)));
      scale = std::max(scale, std::abs(field(d, R)));
    }
    return err / scale;
  };
  auto fit_on = [&](int radii_count, int terms) {
    std::vector<double> radii;
    for (int i = 0; i < radii_count; ++i) radii.push_back(r_in * std::pow(r_out / r_in, double(i) / (radii_count - 1)));
    Eigen::MatrixXcd p(radii_count, D);
    for (int i = 0; i < radii_count; ++i)
      for (int d = 0; d < D; ++d) p(i, d) = field(d, radii[size_t(i)]);
    return fit_ffat(k, radii, p, terms);
  };
  const FfatFit full = fit_on(N + 3, N + 1);
  std::printf("degrees 0..%d, M = %d: condition %.1e, residual %.1e\n", N, N + 1, full.condition,
              full.relative_residual);
  for (double R : {1.25, 1.4, 1.8, 3.0, 5.0, 10.0, 1e4}) EXPECT_LT(map_error(full, R * a), 1e-9) << "R = " << R << " a";
  const FfatFit few = fit_on(6, 4);
  double few_worst = 0;
  for (double R : {1.25, 1.4, 1.8, 3.0}) few_worst = std::max(few_worst, map_error(few, R * a));
  std::printf("M = 4 on 6 radii: worst error over 1.25a-3a %.2e\n", few_worst);
  EXPECT_GT(few_worst, 0.1);
}

// Leave-one-radius-out misfits from the QR-reduced samples equal fitting without each radius and
// predicting it over every direction, for M up to 16 (the most a map holds, where the fit's
// condition number is ~1e13), on a field rich in high degrees that no M holds exactly.
TEST(FfatFit, LeaveOneOutMisfitsFromReducedSamplesEqualTheFitsWithoutEachRadius) {
  const double k = 90.0;  // the can's 5 kHz modes: a = 0.128, radii 1.25a..10a
  const int N = 30, D = 300, nr = 18, max_terms = 16;
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::vector<double> radii;
  for (int i = 0; i < nr; ++i) radii.push_back(0.16 * std::pow(8.0, double(i) / (nr - 1)));
  const std::vector<cd> h_in = spherical_hankel1_upto(N, k * radii[0]);
  Eigen::MatrixXcd p(nr, D);
  for (int d = 0; d < D; ++d) {
    std::vector<cd> c(N + 1);
    for (int n = 0; n <= N; ++n) c[size_t(n)] = std::pow(10.0, -n / 6.0) * cd(normal(rng), normal(rng)) / std::abs(h_in[size_t(n)]);
    for (int i = 0; i < nr; ++i) {
      const std::vector<cd> h = spherical_hankel1_upto(N, k * radii[size_t(i)]);
      p(i, d) = 0;
      for (int n = 0; n <= N; ++n) p(i, d) += c[size_t(n)] * h[size_t(n)];
    }
  }
  const std::vector<double> misfit = ffat_leave_one_out_misfits(k, radii, p, max_terms);
  ASSERT_EQ(misfit.size(), size_t(max_terms));
  for (int M = 1; M <= max_terms; ++M) {
    double want = 0;
    for (int out = 0; out < nr; ++out) {
      std::vector<double> r;
      Eigen::MatrixXcd rest(nr - 1, D);
      for (int i = 0, row = 0; i < nr; ++i)
        if (i != out) {
          r.push_back(radii[size_t(i)]);
          rest.row(row++) = p.row(i);
        }
      const FfatFit fit = fit_ffat(k, r, rest, M);
      Eigen::RowVectorXcd predicted = Eigen::RowVectorXcd::Zero(D);
      for (int j = 0; j < M; ++j) predicted += fit.psi.row(j) * std::pow(1 / (k * radii[size_t(out)]), j);
      predicted *= spherical_hankel1(0, k * radii[size_t(out)]);
      want = std::max(want, (predicted - p.row(out)).norm() / p.row(out).norm());
    }
    std::printf("M = %2d: misfit %.4e (refitting %.4e)\n", M, misfit[size_t(M - 1)], want);
    EXPECT_NEAR(misfit[size_t(M - 1)], want, 1e-3 * want) << "M = " << M;
    if (M > 1) {
      EXPECT_LT(misfit[size_t(M - 1)], misfit[size_t(M - 2)]) << "more terms hold this field better";
    }
  }
  EXPECT_THROW(ffat_leave_one_out_misfits(k, radii, p, nr - 1), std::invalid_argument);
}

TEST(FfatFit, ConditionNumbersMatchTheReferenceTable) {
  // docs/theory.md §2.4: radius sets in units of a, then the condition for M = 1..5 (0: not listed).
  struct Row {
    double r0, ratio;
    int count;
    double cond[5];
  };
  const Row rows[] = {{1.25, 1.25, 3, {1, 11, 200, 0, 0}},
                      {2.0, 1.5, 4, {1, 5.2, 41, 470, 0}},
                      {2.0, 2.0, 6, {1, 3.3, 18, 150, 2100}}};
  const double a = 0.1;
  int compared = 0;
  for (const Row& row : rows) {
    const auto radii = geometric_radii(row.r0 * a, row.ratio, row.count);
    // A field with q = p/h_0 the same at every radius: unit row weights, so the condition is the
    // column-scaled Vandermonde's of the table.
    Eigen::MatrixXcd samples(row.count, 2);
    for (int i = 0; i < row.count; ++i) samples.row(i).setConstant(spherical_hankel1(0, 3.0 * radii[size_t(i)]));
    // The table also lists M = nR (interpolation), which fit_ffat refuses (it needs M+1 radii).
    for (int M = 1; M + 1 <= row.count; ++M) {
      if (row.cond[M - 1] == 0) continue;
      Eigen::MatrixXcd samples40 = samples;
      for (int i = 0; i < row.count; ++i) samples40.row(i).setConstant(spherical_hankel1(0, 40.0 * radii[size_t(i)]));
      const double c1 = fit_ffat(3.0, radii, samples, M).condition, c2 = fit_ffat(40.0, radii, samples40, M).condition;
      EXPECT_NEAR(c1, row.cond[M - 1], 0.2 * row.cond[M - 1]) << "r0 " << row.r0 << " ratio " << row.ratio << " M " << M;
      EXPECT_NEAR(c1, c2, 1e-9 * c1) << "the scaled condition should not depend on k";
      ++compared;
    }
  }
  EXPECT_EQ(compared, 10);
}

TEST(FfatFit, RejectsBadInputs) {
  const Eigen::MatrixXcd p = Eigen::MatrixXcd::Ones(3, 4);
  expect_input_error([&] { fit_ffat(1.0, {1.0, 2.0, 3.0}, p, 3); }, {"at least M+1 radii"});
  expect_input_error([&] { fit_ffat(1.0, {1.0, -2.0, 3.0}, p, 2); }, {"radius 1"});
  expect_input_error([&] { fit_ffat(1.0, {1.0, 2.0, 1.0}, p, 2); }, {"duplicate"});
  expect_input_error([&] { fit_ffat(1.0, {1.0, 2.0}, p, 1); }, {"rows"});
  expect_input_error([&] { fit_ffat(0.0, {1.0, 2.0, 3.0}, p, 2); }, {"wavenumber"});
  expect_input_error([&] { fit_ffat(1.0, {1.0, 2.0, 3.0}, p, 0); }, {"M >= 1"});
  Eigen::MatrixXcd bad = p;
  bad(2, 1) = cd(std::nan(""), 0.0);
  expect_input_error([&] { fit_ffat(1.0, {1.0, 2.0, 3.0}, bad, 2); }, {"radius 2, direction 1", "not finite"});
}

// ---------------------------------------------------------------------------------------------
// The angular map (docs/theory.md §2.1, §2.5)
// ---------------------------------------------------------------------------------------------

TEST(FfatMap, GridsAndDirectionsAreRowMajorThetaThenPhi) {
  const auto theta = ffat_theta_grid(5), phi = ffat_phi_grid(4);
  ASSERT_EQ(theta.size(), 5u);
  EXPECT_EQ(theta.front(), 0.0);
  EXPECT_EQ(theta.back(), kPi);
  EXPECT_DOUBLE_EQ(theta[2], kPi / 2);
  EXPECT_DOUBLE_EQ(phi[1], kPi / 2);
  EXPECT_DOUBLE_EQ(phi[3], 1.5 * kPi);
  const auto d = ffat_grid_directions(5, 4);
  ASSERT_EQ(d.size(), 20u);
  EXPECT_LT((d[0] - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);               // θ_0: north pole
  EXPECT_LT((d[2 * 4 + 1] - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);       // θ_2 = π/2, φ_1 = π/2
  EXPECT_LT((d[2 * 4 + 2] - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);      // φ_2 = π
  EXPECT_LT((d[19] - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);             // south pole
  for (const auto& v : d) EXPECT_NEAR(v.norm(), 1.0, 1e-15);
}

TEST(FfatMap, PressureReproducesExactSpheresAtGridDirections) {
  const Medium air;
  for (int n : {0, 1, 2}) {
    SphereRadiator s;
    s.n = n, s.m = n == 2 ? -1 : 0, s.radius = 0.1;
    const double omega = 2 * kPi * 1200.0;
    const int nt = 9, np = 12;
    const FfatModeMap m = exact_map(s, air, omega, nt, np, n + 1);
    EXPECT_EQ(m.terms(), n + 1);
    const double psi_scale = m.psi[0].cwiseAbs().maxCoeff();
    ASSERT_GT(psi_scale, 0.0);
    for (double R : {0.15, 0.4, 2.0, 50.0})
      for (int i : {0, 2, 5, 8})
        for (int l : {0, 3, 11}) {
          const Eigen::Vector3d x = R * direction(m.theta[size_t(i)], m.phi[size_t(l)]);
          const cd want = exact_pressure(s, air, omega, x);
          EXPECT_LE(std::abs(m.pressure(x) - want), 1e-12 * psi_scale / (m.wavenumber * R) + 1e-13 * std::abs(want))
              << "n " << n << " R " << R << " node " << i << "," << l;
        }
  }
  // The pulsating sphere's Ψ_1 is constant: exact in every direction, not only at the nodes.
  SphereRadiator s;
  const double omega = 2 * kPi * 800.0;
  const FfatModeMap m = exact_map(s, air, omega, 3, 4, 1);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.3, -0.7, 0.2), Eigen::Vector3d(-2, 1, -5)})
    EXPECT_LT(std::abs(m.pressure(x) - exact_pressure(s, air, omega, x)), 1e-13 * std::abs(exact_pressure(s, air, omega, x)));
}

namespace {

// A smooth field of the direction, periodic in φ and regular at the poles, and its map on the
// grid of level `level` (nθ = 8·2^level + 1, nφ = 16·2^level), bilinear.
std::complex<double> smooth_field(double theta, double phi) {
  const Eigen::Vector3d d = direction(theta, phi);
  return std::exp(I * (1.1 * d.x() + 0.6 * d.y() - 0.4 * d.z())) + d.z() * d.z() * d.x();
}
FfatModeMap smooth_field_map(int level) {
  const int nt = 8 * (1 << level) + 1, np = 16 * (1 << level);
  FfatModeMap m;
  m.wavenumber = 1.0;
  m.theta = ffat_theta_grid(nt);
  m.phi = ffat_phi_grid(np);
  Eigen::MatrixXcd psi(nt, np);
  for (int i = 0; i < nt; ++i)
    for (int l = 0; l < np; ++l) psi(i, l) = smooth_field(m.theta[size_t(i)], m.phi[size_t(l)]);
  m.psi = {psi};
  return m;
}

}  // namespace

TEST(FfatMap, BilinearInterpolationConvergesAtSecondOrder) {
  auto f = smooth_field;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::pair<double, double>> probes;
  for (int k = 0; k < 400; ++k) probes.emplace_back(std::acos(1 - 2 * u(rng)), 2 * kPi * u(rng));
  std::vector<double> errors;
  for (int level = 0; level < 3; ++level) {
    const FfatModeMap m = smooth_field_map(level);
    double err = 0.0;
    for (auto [t, p] : probes) err = std::max(err, std::abs(m.psi_at(1, t, p) - f(t, p)));
    // Exact at the nodes.
    EXPECT_LT(std::abs(m.psi_at(1, m.theta[3], m.phi[5]) - m.psi[0](3, 5)), 1e-15);
    errors.push_back(err);
  }
  for (int level = 1; level < 3; ++level) {
    const double ratio = errors[size_t(level) - 1] / errors[size_t(level)];
    EXPECT_GT(ratio, 3.3) << "level " << level << ": errors " << errors[size_t(level) - 1] << " -> " << errors[size_t(level)];
    EXPECT_LT(ratio, 4.7);
  }
  EXPECT_LT(errors.back(), 1e-2);
}

// The compact maps' bicubic reading: third order on the same smooth field (Catmull-Rom: the
// error falls about 8-fold per halving of h), at the poles too, where the rows beyond the pole are those half a
// turn round on its other side; exact at the nodes.
TEST(FfatMap, BicubicInterpolationConvergesAtThirdOrderAcrossThePoles) {
  auto f = smooth_field;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::pair<double, double>> probes;
  for (int k = 0; k < 400; ++k) probes.emplace_back(std::acos(1 - 2 * u(rng)), 2 * kPi * u(rng));
  for (int k = 0; k < 100; ++k) probes.emplace_back(0.2 * u(rng), 2 * kPi * u(rng));          // by the north pole
  for (int k = 0; k < 100; ++k) probes.emplace_back(kPi - 0.2 * u(rng), 2 * kPi * u(rng));   // and the south
  std::vector<double> errors, bilinear;
  for (int level = 0; level < 3; ++level) {
    FfatModeMap m = smooth_field_map(level);
    const Eigen::MatrixXcd psi = m.psi[0];
    double err_bilinear = 0.0;
    for (auto [t, p] : probes) err_bilinear = std::max(err_bilinear, std::abs(m.psi_at(1, t, p) - f(t, p)));
    m.interpolation = FfatInterpolation::cubic;
    double err = 0.0;
    for (auto [t, p] : probes) err = std::max(err, std::abs(m.psi_at(1, t, p) - f(t, p)));
    EXPECT_LT(std::abs(m.psi_at(1, m.theta[3], m.phi[5]) - psi(3, 5)), 1e-14);
    EXPECT_LT(std::abs(m.psi_at(1, 0.0, 1.0) - psi(0, 0)), 1e-14);  // the pole: one value
    errors.push_back(err);
    bilinear.push_back(err_bilinear);
  }
  for (int level = 1; level < 3; ++level) {
    const double ratio = errors[size_t(level) - 1] / errors[size_t(level)];
    EXPECT_GT(ratio, 6.5) << "level " << level << ": errors " << errors[size_t(level) - 1] << " -> " << errors[size_t(level)];
  }
  // On the finest grid, an order of magnitude below the bilinear reading of the same nodes.
  EXPECT_LT(errors.back(), 0.1 * bilinear.back());
}

// make_compact keeps the coarsest subgrid within its tolerance: a field of low degree on a fine
// grid goes to every fourth node, and what it keeps holds the dropped nodes and the given
// directions to the tolerance; a tolerance below what any subgrid reaches keeps the full grid.
TEST(FfatMap, CompactFormKeepsTheCoarsestSubgridWithinItsTolerance) {
  auto f = [](int j, double theta, double phi) {
    const Eigen::Vector3d d = direction(theta, phi);
    return std::complex<double>(j + 1.0, 0.3) * std::exp(I * (0.9 * d.x() - 0.5 * d.z())) + d.y() * d.z();
  };
  FfatModeMap fine;
  fine.wavenumber = 10.0;
  fine.radii = {0.2, 0.3, 0.5, 0.8};
  const int nt = 65, np = 128;
  fine.theta = ffat_theta_grid(nt);
  fine.phi = ffat_phi_grid(np);
  for (int j = 0; j < 2; ++j) {
    Eigen::MatrixXcd psi(nt, np);
    for (int i = 0; i < nt; ++i)
      for (int l = 0; l < np; ++l) psi(i, l) = f(j, fine.theta[size_t(i)], fine.phi[size_t(l)]);
    fine.psi.push_back(psi);
  }
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> held_out(48);
  std::vector<std::complex<double>> exact(48);
  for (size_t d = 0; d < held_out.size(); ++d) {
    held_out[d] = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    exact[d] = f(0, std::acos(held_out[d].z()), std::atan2(held_out[d].y(), held_out[d].x()));
  }
  FfatModeMap compact = fine;
  const double error = make_compact(&compact, held_out, exact, 1e-3);
  EXPECT_EQ(compact.interpolation, FfatInterpolation::cubic);
  EXPECT_EQ(compact.theta.size(), 17u);  // every fourth node
  EXPECT_EQ(compact.phi.size(), 32u);
  EXPECT_LE(error, 1e-3);
  double worst = 0, scale = 0;
  for (size_t d = 0; d < held_out.size(); ++d) {
    const double theta = std::acos(held_out[d].z()), phi = std::atan2(held_out[d].y(), held_out[d].x());
    worst = std::max(worst, std::abs(compact.psi_at(1, theta, phi) - exact[d]));
    scale = std::max(scale, std::abs(exact[d]));
  }
  EXPECT_LE(worst / scale, 1e-3);
  // Stored values are 32-bit floats.
  volatile float as_float = float(compact.psi[1](3, 7).real());  // volatile: see rounded_to_float
  EXPECT_EQ(compact.psi[1](3, 7).real(), double(as_float));
  EXPECT_NE(compact.psi[1](3, 7).real(), fine.psi[1](12, 28).real());  // the value there, rounded
  FfatModeMap strict = fine;
  make_compact(&strict, held_out, exact, 1e-12);
  EXPECT_EQ(strict.theta.size(), size_t(nt));
  EXPECT_EQ(strict.interpolation, FfatInterpolation::cubic);
  EXPECT_THROW(make_compact(&strict, held_out, exact, 1e-3), std::invalid_argument);  // compact already
}

TEST(FfatMap, InterpolationIsPeriodicInPhi) {
  FfatModeMap m;
  m.wavenumber = 2.0;
  m.theta = ffat_theta_grid(3);
  m.phi = ffat_phi_grid(4);
  Eigen::MatrixXcd psi(3, 4);
  psi << 1, 2, 3, 4, 10, 20, 30, 40, 5, 5, 5, 5;
  m.psi = {psi};
  // Between the last node (3π/2) and 2π ≡ node 0: halfway gives the mean of 40 and 10.
  EXPECT_NEAR(m.psi_at(1, kPi / 2, 1.75 * kPi).real(), 25.0, 1e-12);
  EXPECT_NEAR(m.psi_at(1, kPi / 2, -0.25 * kPi).real(), 25.0, 1e-12);
  EXPECT_NEAR(m.psi_at(1, kPi / 2, 2 * kPi + 0.25 * kPi).real(), 15.0, 1e-12);
  EXPECT_NEAR(m.psi_at(1, kPi / 4, 0.0).real(), 5.5, 1e-12);
  EXPECT_NEAR(m.psi_at(1, kPi, 1.0).real(), 5.0, 1e-12);
  EXPECT_THROW(m.psi_at(2, 0.1, 0.1), std::out_of_range);
  // p = h_0(kR) Ψ_1 with M = 1.
  const Eigen::Vector3d x(0.0, 3.0, 0.0);  // θ = π/2, φ = π/2: node (1, 1) = 20
  EXPECT_LT(std::abs(m.pressure(x) - spherical_hankel1(0, 6.0) * 20.0), 1e-14);
}

// ---------------------------------------------------------------------------------------------
// The file (docs/file-formats.md#ffath5-ffat-maps)
// ---------------------------------------------------------------------------------------------

namespace {

FfatMaps random_maps() {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  FfatMaps maps;
  maps.center = {0.01, -0.02, 0.3};
  maps.bounding_radius = 0.12;
  maps.sound_speed = 340.0;
  maps.air_density = 1.2;
  maps.source_modes_sha256 = std::string(64, 'a');
  maps.code_version = "0.1.0-test";
  maps.provenance = {{"preset", "draft"}, {"mesh_path", "shells"}};
  const int grids[2][3] = {{5, 8, 2}, {9, 16, 4}};  // nθ, nφ, M
  for (int i = 0; i < 2; ++i) {
    FfatModeMap m;
    m.frequency_hz = 400.0 * (i + 1) + 0.123;
    m.wavenumber = 2 * kPi * m.frequency_hz / maps.sound_speed;
    m.theta = ffat_theta_grid(grids[i][0]);
    m.phi = ffat_phi_grid(grids[i][1]);
    for (int j = 0; j < grids[i][2]; ++j) {
      Eigen::MatrixXcd psi(grids[i][0], grids[i][1]);
      for (Eigen::Index k = 0; k < psi.size(); ++k) psi.data()[k] = cd(g(rng), g(rng)) * std::pow(10.0, g(rng));
      m.psi.push_back(psi);
    }
    m.radii = geometric_radii(0.2 + 0.01 * i, 1.5, grids[i][2] + 1);
    m.fit_residual = 1e-3 * std::fabs(g(rng));
    m.fit_condition = 40 + g(rng);
    m.solve_seconds = 2.5 + i;
    m.unknowns = 18900 + i;
    maps.modes.push_back(m);
    maps.radiation_damping.push_back(0.01 * (i + 1) + 1e-17);
  }
  return maps;
}

// Raw HDF5 edits that shellsound's own writer never makes, to build broken files.
struct RawFile {
  explicit RawFile(const std::string& path) : id(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {}
  ~RawFile() { H5Fclose(id); }
  void delete_attr(const std::string& obj, const std::string& name) { ASSERT_GE(H5Adelete_by_name(id, obj.c_str(), name.c_str(), H5P_DEFAULT), 0); }
  void delete_link(const std::string& name) { ASSERT_GE(H5Ldelete(id, name.c_str(), H5P_DEFAULT), 0); }
  void replace_dataset(const std::string& name, const std::vector<double>& v, const std::vector<hsize_t>& dims) {
    if (H5Lexists(id, name.c_str(), H5P_DEFAULT) > 0) delete_link(name);
    hid_t space = H5Screate_simple(int(dims.size()), dims.data(), nullptr);
    hid_t ds = H5Dcreate2(id, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    H5Dclose(ds);
    H5Sclose(space);
  }
  void set_string(const std::string& obj, const std::string& name, const std::string& value) {
    if (H5Aexists_by_name(id, obj.c_str(), name.c_str(), H5P_DEFAULT) > 0) delete_attr(obj, name);
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size() + 1);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(id, obj.c_str(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Awrite(a, type, value.c_str()), 0);
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
  }
  void set_double(const std::string& obj, const std::string& name, double value) {
    if (H5Aexists_by_name(id, obj.c_str(), name.c_str(), H5P_DEFAULT) > 0) delete_attr(obj, name);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(id, obj.c_str(), name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(H5Awrite(a, H5T_NATIVE_DOUBLE, &value), 0);
    H5Aclose(a);
    H5Sclose(space);
  }
  hid_t id;
};

void expect_same(const FfatMaps& a, const FfatMaps& b) {
  EXPECT_EQ(a.center, b.center);
  EXPECT_EQ(a.bounding_radius, b.bounding_radius);
  EXPECT_EQ(a.sound_speed, b.sound_speed);
  EXPECT_EQ(a.air_density, b.air_density);
  EXPECT_EQ(a.time_convention, b.time_convention);
  EXPECT_EQ(a.radiation_damping, b.radiation_damping);
  EXPECT_EQ(a.source_modes_sha256, b.source_modes_sha256);
  EXPECT_EQ(a.code_version, b.code_version);
  EXPECT_EQ(a.provenance, b.provenance);
  ASSERT_EQ(a.modes.size(), b.modes.size());
  for (size_t i = 0; i < a.modes.size(); ++i) {
    const FfatModeMap &x = a.modes[i], &y = b.modes[i];
    EXPECT_EQ(x.frequency_hz, y.frequency_hz);
    EXPECT_EQ(x.wavenumber, y.wavenumber);
    EXPECT_EQ(x.theta, y.theta);
    EXPECT_EQ(x.phi, y.phi);
    EXPECT_EQ(x.radii, y.radii);
    EXPECT_EQ(x.fit_residual, y.fit_residual);
    EXPECT_EQ(x.fit_condition, y.fit_condition);
    EXPECT_EQ(x.solve_seconds, y.solve_seconds);
    EXPECT_EQ(x.unknowns, y.unknowns);
    EXPECT_EQ(x.interpolation, y.interpolation);
    ASSERT_EQ(x.terms(), y.terms());
    for (int j = 0; j < x.terms(); ++j) EXPECT_TRUE(x.psi[size_t(j)] == y.psi[size_t(j)]) << "mode " << i << " term " << j;
  }
}

}  // namespace

using FfatFile = TempDir;

// A compact map (bicubic, 32-bit floats in HDF5's shuffle and deflate filters) reads back as it
// was held: its values already rounded to floats, its interpolation named on its group.
TEST_F(FfatFile, CompactMapsRoundTripAsFloatsWithTheirInterpolation) {
  FfatMaps maps = random_maps();
  for (FfatModeMap& m : maps.modes) {
    m.interpolation = FfatInterpolation::cubic;
    for (Eigen::MatrixXcd& psi : m.psi)
      for (Eigen::Index k = 0; k < psi.size(); ++k) {
        volatile float re = float(psi.data()[k].real()), im = float(psi.data()[k].imag());  // not folded away
        psi.data()[k] = {double(re), double(im)};
      }
  }
  const std::string p = path("compact.ffat.h5");
  write_ffat_file(maps, p);
  expect_same(maps, read_ffat_file(p));
  {
    const h5::File f = h5::File::open_read(p);
    EXPECT_EQ(f.attr_string("/ffat/mode_00001", "interpolation"), "cubic");
    h5::Handle ds(H5Dopen2(f.id(), "/ffat/mode_00001/psi_re", H5P_DEFAULT));
    h5::Handle type(H5Dget_type(ds.id()));
    EXPECT_EQ(H5Tget_size(type.id()), 4u);  // 32-bit floats
  }
  // An interpolation the reader does not know is refused, naming it.
  {
    RawFile raw(p);
    raw.set_string("/ffat/mode_00000", "interpolation", "spline");
  }
  try {
    read_ffat_file(p);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.problem()).find("interpolation"), std::string::npos) << e.problem();
  }
}

TEST_F(FfatFile, RoundTripIsBitExact) {
  const FfatMaps maps = random_maps();
  const std::string p = path("obj.ffat.h5");
  write_ffat_file(maps, p);
  const FfatMaps back = read_ffat_file(p);
  expect_same(maps, back);
  EXPECT_EQ(back.created_by, "shellsound " SHELLSOUND_VERSION);
  // The layout of docs/file-formats.md#ffath5-ffat-maps, read without our reader.
  const h5::File f = h5::File::open_read(p);
  EXPECT_EQ(f.attr_string("/", "schema"), "shellsound.ffat");
  EXPECT_EQ(f.attr_int("/", "schema_version"), 1);
  EXPECT_EQ(f.attr_string("/", "preset"), "draft");
  EXPECT_EQ(f.shape("/ffat/mode_00001/psi_re"), (std::vector<hsize_t>{4, 9, 16}));
  const std::vector<double> re = f.read_doubles("/ffat/mode_00001/psi_re");
  EXPECT_EQ(re[(2 * 9 + 3) * 16 + 7], maps.modes[1].psi[2](3, 7).real());  // [j, θ, φ] row-major
  EXPECT_EQ(f.read_doubles("/modes/frequencies")[1], maps.modes[1].frequency_hz);
  EXPECT_EQ(f.attr_int("/ffat/mode_00000", "terms"), 2);
  EXPECT_EQ(ffat_bytes(maps), (2 * 5 * 8 + 4 * 9 * 16) * 16);
  const std::string summary = ffat_summary(back);
  for (const char* s : {"2, 400.123 .. 800.123 Hz", "terms M", "2 .. 4", "preset", "draft", "bounding radius", "0.12 m"})
    EXPECT_NE(summary.find(s), std::string::npos) << s << " not in\n" << summary;
  EXPECT_NO_THROW(require_ffat_source(back, std::string(64, 'a'), p));
  expect_input_error([&] { require_ffat_source(back, std::string(64, 'b'), p); }, {p, "another modal model", "shellsound transfer"});
}

TEST_F(FfatFile, SidecarModeGroupRoundTrip) {
  const FfatMaps maps = random_maps();
  const std::string p = path("sidecar.h5");
  {
    h5::File f = h5::File::create(p);
    write_ffat_mode(f, 7, maps.modes[1]);
  }
  const h5::File f = h5::File::open_read(p);
  EXPECT_TRUE(f.exists("/ffat/mode_00007/psi_im"));
  const FfatModeMap m = read_ffat_mode(f, 7);
  EXPECT_EQ(m.frequency_hz, maps.modes[1].frequency_hz);
  EXPECT_TRUE(m.psi[3] == maps.modes[1].psi[3]);
  EXPECT_EQ(m.radii, maps.modes[1].radii);
  expect_input_error([&] { read_ffat_mode(f, 6); }, {"/ffat/mode_00006", "missing"});
}

TEST_F(FfatFile, WriterRefusesBrokenMapsAndLeavesNoFile) {
  const std::string p = path("bad.ffat.h5");
  FfatMaps maps = random_maps();
  maps.modes[1].psi[2](1, 1) = cd(NAN, 0);
  EXPECT_THROW(write_ffat_file(maps, p), std::logic_error);
  maps = random_maps();
  maps.modes[0].radii[0] = 0.1;  // inside the bounding sphere
  EXPECT_THROW(write_ffat_file(maps, p), std::logic_error);
  maps = random_maps();
  maps.modes[0].radii.pop_back();  // nR = M
  EXPECT_THROW(write_ffat_file(maps, p), std::logic_error);
  maps = random_maps();
  maps.radiation_damping.pop_back();
  EXPECT_THROW(write_ffat_file(maps, p), std::logic_error);
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(FfatFile, ReaderRejectsCorruptForeignAndIncompleteFiles) {
  const FfatMaps maps = random_maps();
  const std::string good = path("good.ffat.h5");
  write_ffat_file(maps, good);
  int counter = 0;
  // Copies the good file, applies `edit`, and expects read_ffat_file to name the problem.
  auto check = [&](const std::function<void(RawFile&)>& edit, const std::vector<std::string>& needles) {
    const std::string p = path("case" + std::to_string(counter++) + ".ffat.h5");
    fs::copy_file(good, p);
    {
      RawFile raw(p);
      edit(raw);
    }
    std::vector<std::string> all = needles;
    all.push_back(p);
    expect_input_error([&] { read_ffat_file(p); }, all);
  };
  check([](RawFile& f) { f.delete_attr("/", "schema"); }, {"schema", "not a shellsound artifact"});
  check([](RawFile& f) { f.set_string("/", "schema", "shellsound.modes"); }, {"shellsound.modes", "not an FFAT map file"});
  check([](RawFile& f) { f.set_double("/", "schema_version", 2); }, {"schema_version", "version 1"});
  check([](RawFile& f) { f.delete_attr("/", "source_modes_sha256"); }, {"source_modes_sha256", "missing", "shellsound transfer"});
  check([](RawFile& f) { f.set_string("/", "time_convention", "exp(+i omega t)"); }, {"time_convention", "conjugate"});
  check([](RawFile& f) { f.set_double("/", "bounding_radius", 0.5); }, {"/ffat/mode_00000/radii", "bounding sphere"});
  check([](RawFile& f) { f.set_double("/", "sound_speed", NAN); }, {"sound_speed", "not finite"});
  check([](RawFile& f) { f.delete_link("/ffat/mode_00001/radii"); }, {"/ffat/mode_00001/radii", "missing dataset"});
  check([](RawFile& f) { f.delete_link("/ffat/mode_00001"); }, {"/ffat"});
  check([](RawFile& f) { f.delete_attr("/ffat/mode_00000", "wavenumber"); }, {"wavenumber", "missing"});
  check([](RawFile& f) { f.set_double("/ffat/mode_00000", "wavenumber", 1.0); }, {"wavenumber", "2*pi*f/c"});
  check([](RawFile& f) { f.set_double("/ffat/mode_00000", "terms", 3); }, {"terms", "does not match"});
  check([](RawFile& f) { f.replace_dataset("/modes/radiation_damping", {0.1}, {1}); }, {"/modes/radiation_damping", "entries"});
  check([](RawFile& f) { f.replace_dataset("/modes/frequencies", {400.123, 800.123, 900.0}, {3}); }, {"/modes/radiation_damping"});
  check([](RawFile& f) { f.replace_dataset("/ffat/mode_00000/theta", {0.0, 1.0, 0.5, 2.0, 3.14159265358979}, {5}); },
        {"theta", "non-increasing"});
  check([](RawFile& f) { f.replace_dataset("/ffat/mode_00000/theta", {0.0, 1.0, 3.14159265358979}, {3}); },
        {"psi_re", "has shape [2, 5, 8]", "ntheta"});
  check([](RawFile& f) { f.replace_dataset("/ffat/mode_00000/radii", {0.2, 0.3}, {2}); }, {"radii", "nR >= M+1"});
  check([](RawFile& f) { f.replace_dataset("/ffat/mode_00000/radii", {0.3, 0.2, 0.4}, {3}); }, {"radii", "increasing"});
  check([](RawFile& f) {
    std::vector<double> v(2 * 5 * 8, 1.0);
    v[17] = NAN;
    f.replace_dataset("/ffat/mode_00000/psi_im", v, {2, 5, 8});
  }, {"psi_im", "non-finite"});
  check([](RawFile& f) { f.replace_dataset("/ffat/mode_00000/psi_im", std::vector<double>(2 * 5 * 7, 0.0), {2, 5, 7}); },
        {"psi_im", "psi_re has"});

  // Not HDF5 at all, and missing.
  const std::string junk = path("junk.ffat.h5");
  std::ofstream(junk) << "this is not HDF5\n";
  expect_input_error([&] { read_ffat_file(junk); }, {junk, "not an HDF5 file"});
  expect_input_error([&] { read_ffat_file(path("missing.ffat.h5")); }, {"no such file"});
  // A truncated file.
  const std::string cut = path("cut.ffat.h5");
  fs::copy_file(good, cut);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  EXPECT_THROW(read_ffat_file(cut), InputError);
  // The good file still reads.
  EXPECT_NO_THROW(read_ffat_file(good));
}

// ---------------------------------------------------------------------------------------------
// ffat-eval
// ---------------------------------------------------------------------------------------------

namespace {

FfatMaps sphere_maps(const Medium& air) {
  FfatMaps maps;
  maps.center = {0.1, 0.2, -0.1};
  maps.bounding_radius = 0.1;
  maps.sound_speed = air.sound_speed;
  maps.air_density = air.air_density;
  maps.source_modes_sha256 = "test";
  maps.code_version = "test";
  for (int n : {0, 1}) {
    SphereRadiator s;
    s.n = n, s.radius = 0.1, s.center = maps.center;
    const double omega = 2 * kPi * (500.0 + 700.0 * n);
    maps.modes.push_back(exact_map(s, air, omega, 9, 8, n + 1));
    maps.radiation_damping.push_back(exact_radiation_damping(s, air, omega));
  }
  return maps;
}

std::vector<std::vector<double>> read_csv_numbers(const std::string& path, std::string& header) {
  std::ifstream in(path);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string field;
    while (std::getline(s, field, ',')) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

using FfatEval = TempDir;

TEST_F(FfatEval, CsvRoundTripMatchesTheMapsAndTheExactField) {
  const Medium air;
  const FfatMaps maps = sphere_maps(air);
  const std::string ffat = path("s.ffat.h5"), pts = path("points.csv"), out = path("values.csv");
  write_ffat_file(maps, ffat);
  // Points along grid directions (θ = π/4, φ = π/2 and θ = π, the south pole) and an arbitrary one.
  const std::vector<Eigen::Vector3d> x = {maps.center + 0.5 * direction(kPi / 4, kPi / 2),
                                          maps.center + 3.0 * direction(kPi, 0.0),
                                          maps.center + Eigen::Vector3d(0.3, -0.4, 1.2)};
  {
    std::ofstream f(pts);
    f << "x, y, z\r\n";
    for (const auto& p : x) f << std::setprecision(17) << p.x() << "," << p.y() << " ," << p.z() << "\n";
    f << "\n";
  }
  ffat_eval_csv(ffat, pts, -1, out);
  std::string header;
  auto rows = read_csv_numbers(out, header);
  EXPECT_EQ(header, "x,y,z,mode,re,im,abs");
  ASSERT_EQ(rows.size(), 6u);
  for (size_t r = 0; r < rows.size(); ++r) {
    const size_t point = r / 2;
    const int mode = int(r % 2);
    ASSERT_EQ(rows[r].size(), 7u);
    EXPECT_EQ(rows[r][0], x[point].x());
    EXPECT_EQ(rows[r][3], mode);
    const cd p(rows[r][4], rows[r][5]);
    EXPECT_EQ(p, maps.modes[size_t(mode)].pressure(x[point] - maps.center));  // %.17g round-trips doubles
    EXPECT_DOUBLE_EQ(rows[r][6], std::abs(p));
    SphereRadiator s;
    s.n = mode, s.radius = 0.1, s.center = maps.center;
    const double omega = 2 * kPi * (500.0 + 700.0 * mode);
    if (point < 2 || mode == 0) {  // on grid directions, or a constant Ψ: the map is exact
      EXPECT_LT(std::abs(p - exact_pressure(s, air, omega, x[point])), 1e-12 * std::abs(p)) << r;
    }
  }
  // One mode only.
  ffat_eval_csv(ffat, pts, 1, out);
  rows = read_csv_numbers(out, header);
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& row : rows) EXPECT_EQ(row[3], 1.0);
}

TEST_F(FfatEval, BadPointsAndOptionsAreInputErrors) {
  const Medium air;
  const std::string ffat = path("s.ffat.h5"), out = path("values.csv");
  write_ffat_file(sphere_maps(air), ffat);
  auto points = [&](const std::string& text) {
    const std::string p = path("p" + std::to_string(std::hash<std::string>()(text)) + ".csv");
    std::ofstream(p) << text;
    return p;
  };
  expect_input_error([&] { ffat_eval_csv(ffat, points("1,2,3\n"), -1, out); }, {":1:", "header"});
  expect_input_error([&] { ffat_eval_csv(ffat, points("x,y,z\n1,2,3\n1,2\n"), -1, out); }, {":3:", "3 comma-separated"});
  expect_input_error([&] { ffat_eval_csv(ffat, points("x,y,z\n\n1,abc,3\n"), -1, out); }, {":3:", "'abc'", "(y)"});
  expect_input_error([&] { ffat_eval_csv(ffat, points("x,y,z\n1,2,nan\n"), -1, out); }, {":2:", "not a finite number"});
  expect_input_error([&] { ffat_eval_csv(ffat, points("x,y,z\n1,2,3e\n"), -1, out); }, {":2:", "'3e'"});
  expect_input_error([&] { ffat_eval_csv(ffat, points("x,y,z\n"), -1, out); }, {"no points"});
  expect_input_error([&] { ffat_eval_csv(ffat, points(""), -1, out); }, {"empty"});
  expect_input_error([&] { ffat_eval_csv(ffat, points("x,y,z\n5,5,5\n0.12,0.21,-0.1\n"), -1, out); },
                     {"point 2", "inside the bounding sphere", "outside the bounding sphere"});
  expect_input_error([&] { ffat_eval_csv(ffat, points("x,y,z\n5,5,5\n"), 2, out); }, {"--mode 2", "0..1"});
  expect_input_error([&] { ffat_eval_csv(ffat, path("none.csv"), -1, out); }, {"none.csv", "cannot open"});
  expect_input_error([&] { ffat_eval_csv(path("none.ffat.h5"), points("x,y,z\n5,5,5\n"), -1, out); }, {"no such file"});
  EXPECT_FALSE(fs::exists(out));
}
