// The reduced nonlinear integrator (synthesis/nonlinear/nonlinear_synthesis.h) on remainders with known
// behaviour: none (it must reproduce linear synthesis), a hardening quartic potential (energy
// conservation, pitch glide), and one too stiff for the step (the guard).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "common/error.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/nonlinear/nonlinear_synthesis.h"
#include "tests/spectral_peak.h"

using namespace shellsound;
using shellsound::testing_helpers::peak_frequency;

namespace {

ModalOscillators three_modes(double damping_scale) {
  ModalOscillators o;
  o.sample_rate = 44100;
  const double f[3] = {220.0, 530.0, 1710.0};
  o.lambda.resize(3);
  o.damping.resize(3);
  for (int i = 0; i < 3; ++i) {
    const double w = 2 * M_PI * f[i];
    o.lambda[i] = w * w;
    o.damping[i] = damping_scale * 2e-3 * w;
  }
  return o;
}

// V = κ/4 (Σ q_i²)², r = κ |q|² q: a hardening coupling of all modes.
RemainderFunction quartic(double kappa) {
  return [kappa](const Eigen::VectorXd& q, Eigen::VectorXd* f) {
    const double s = q.squaredNorm();
    if (f) *f = kappa * s * q;
    return 0.25 * kappa * s * s;
  };
}

double max_abs(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m = std::max(m, std::abs(v));
  return m;
}

}  // namespace

TEST(NonlinearSynthesis, WithoutRemainderItIsLinearSynthesis) {
  const ModalOscillators o = three_modes(1.0);
  std::vector<ModalImpulse> imp(2);
  imp[0].time = 0.001;
  imp[0].modal = Eigen::Vector3d(0.3, -0.2, 0.1);
  imp[1].time = 0.0123456;
  imp[1].modal = Eigen::Vector3d(-0.1, 0.25, 0.05);
  const Eigen::VectorXcd c = Eigen::Vector3cd({1.0, 0.5}, {-0.3, 0.2}, {0.1, -0.7});
  const auto lin = synthesize_linear(o, imp, c, 8000);
  const NonlinearSynthesisResult nl = synthesize_nonlinear(o, imp, c, 8000, quartic(0.0));
  double diff = 0;
  for (size_t n = 0; n < lin.size(); ++n) diff = std::max(diff, std::abs(lin[n] - nl.samples[n]));
  EXPECT_LE(diff, 1e-12 * max_abs(lin));
  EXPECT_EQ(nl.substeps, 1);
}

// A moving listener (a dropped object): the transfer changes per block. Without remainder the
// integrator must give linear synthesis with the same varying transfer, for every channel.
TEST(NonlinearSynthesis, VaryingTransferWithoutRemainderIsLinearVaryingSynthesis) {
  const ModalOscillators o = three_modes(1.0);
  std::vector<ModalImpulse> imp(2);
  imp[0].time = 0.001;
  imp[0].modal = Eigen::Vector3d(0.3, -0.2, 0.1);
  imp[1].time = 0.0123456;
  imp[1].modal = Eigen::Vector3d(-0.1, 0.25, 0.05);
  const int n = 8000, block = 256, blocks = (n + block - 1) / block;
  std::vector<Eigen::MatrixXcd> C(2, Eigen::MatrixXcd(3, blocks + 1));
  for (int b = 0; b <= blocks; ++b)
    for (int i = 0; i < 3; ++i) {
      C[0](i, b) = std::polar(1.0 + 0.3 * i, 0.05 * b + i);
      C[1](i, b) = std::polar(0.5, -0.08 * b * (i + 1));
    }
  NonlinearSynthesisOptions opt;
  opt.extra_transfers = {C[1].col(0)};
  opt.varying_transfers = C;
  opt.transfer_block = block;
  const NonlinearSynthesisResult nl = synthesize_nonlinear(o, imp, C[0].col(0), n, quartic(0.0), opt);
  ASSERT_EQ(nl.extra_samples.size(), 1u);
  for (int ch = 0; ch < 2; ++ch) {
    const auto lin = synthesize_linear_varying(o, imp, C[size_t(ch)], block, n);
    const std::vector<double>& y = ch == 0 ? nl.samples : nl.extra_samples[0];
    double diff = 0;
    for (size_t k = 0; k < lin.size(); ++k) diff = std::max(diff, std::abs(lin[k] - y[k]));
    std::printf("channel %d: max |nonlinear - linear| / max |linear| = %.3g\n", ch, diff / max_abs(lin));
    EXPECT_LE(diff, 1e-10 * max_abs(lin));
  }
  // And the varying kernel with a constant transfer is the fixed-transfer kernel.
  Eigen::MatrixXcd still(3, blocks + 1);
  for (int b = 0; b <= blocks; ++b) still.col(b) = C[0].col(0);
  const auto a = synthesize_linear_varying(o, imp, still, block, n), b = synthesize_linear(o, imp, C[0].col(0), n);
  double diff = 0;
  for (size_t k = 0; k < a.size(); ++k) diff = std::max(diff, std::abs(a[k] - b[k]));
  EXPECT_LE(diff, 1e-10 * max_abs(b));
}

// Undamped, strongly nonlinear (V above 5 % of the energy): E = Σ ½ω²|q̂|² + V drifts <= 0.5 %
// over 10⁵ steps, and the pitch of the fundamental glides down as the motion decays when damped.
TEST(NonlinearSynthesis, EnergyIsConservedUndampedOverOneHundredThousandSteps) {
  const ModalOscillators o = three_modes(0.0);
  std::vector<ModalImpulse> imp(1);
  imp[0].time = 0;
  imp[0].modal = Eigen::Vector3d(1.0, 0.4, 0.2);
  const double q_peak = 1.0 / (2 * M_PI * 220.0);
  const double kappa = 1.2 * o.lambda[0] / (q_peak * q_peak);  // hardening of order one at the peak
  NonlinearSynthesisOptions opt;
  opt.record_energy = true;
  const Eigen::VectorXcd c = Eigen::Vector3cd(1.0, 1.0, 1.0);
  const NonlinearSynthesisResult r = synthesize_nonlinear(o, imp, c, 100000, quartic(kappa), opt);
  EXPECT_GE(r.max_remainder_energy, 0.05 * r.input_energy);
  const double e0 = r.energy[1];
  double drift = 0;
  for (double e : r.energy) drift = std::max(drift, std::abs(e / e0 - 1));
  std::printf("quartic: V/E %.3f, energy drift %.2e over 1e5 steps, %d sub-step(s)\n",
              r.max_remainder_energy / r.input_energy, drift, r.substeps);
  EXPECT_LE(drift, 5e-3);
}

TEST(NonlinearSynthesis, HardeningGivesAPitchGlideThatLinearSynthesisDoesNot) {
  ModalOscillators o = three_modes(0.0);
  o.lambda.conservativeResize(1);
  o.damping = Eigen::VectorXd::Constant(1, 8.0);  // decays by e^-4 in 1 s
  std::vector<ModalImpulse> imp(1);
  imp[0].time = 0;
  imp[0].modal = Eigen::VectorXd::Constant(1, 1.0);
  const double q_peak = 1.0 / (2 * M_PI * 220.0);
  const double kappa = 0.5 * o.lambda[0] / (q_peak * q_peak);
  const Eigen::VectorXcd c = Eigen::VectorXcd::Constant(1, 1.0);
  const int n = 44100;
  const auto nl = synthesize_nonlinear(o, imp, c, n, quartic(kappa)).samples;
  const auto lin = synthesize_linear(o, imp, c, n);
  const int len = 4096;
  const double f_early_nl = peak_frequency(nl, int(0.05 * 44100), len, 44100, 200, 300);
  const double f_late_nl = peak_frequency(nl, int(0.5 * 44100), len, 44100, 200, 300);
  const double f_early = peak_frequency(lin, int(0.05 * 44100), len, 44100, 200, 240);
  const double f_late = peak_frequency(lin, int(0.5 * 44100), len, 44100, 200, 240);
  std::printf("glide: nonlinear %.3f -> %.3f Hz, linear %.4f -> %.4f Hz\n", f_early_nl, f_late_nl, f_early, f_late);
  EXPECT_GE(f_early_nl / f_late_nl - 1, 5e-3);
  EXPECT_LE(std::abs(f_early / f_late - 1), 1e-4);
}

// A remainder far too stiff for the audio step: the guard retries with sub-steps, and either the
// result stays passive or the run stops with NumericalError; never a non-finite or amplified sound.
TEST(NonlinearSynthesis, AnUnstableStepIsSubSteppedOrRefused) {
  ModalOscillators o = three_modes(1.0);
  std::vector<ModalImpulse> imp(1);
  imp[0].time = 0;
  imp[0].modal = Eigen::Vector3d(1.0, 0.4, 0.2);
  const double q_peak = 1.0 / (2 * M_PI * 220.0);
  const double kappa = 3e3 * o.lambda[2] / (q_peak * q_peak);
  const Eigen::VectorXcd c = Eigen::Vector3cd(1.0, 1.0, 1.0);
  NonlinearSynthesisOptions opt;
  opt.max_substeps = 4;
  try {
    const NonlinearSynthesisResult r = synthesize_nonlinear(o, imp, c, 20000, quartic(kappa), opt);
    EXPECT_LE(r.max_energy, (1 + opt.energy_tolerance) * r.input_energy);
    for (double y : r.samples) ASSERT_TRUE(std::isfinite(y));
    EXPECT_GT(r.substeps, 1);
    std::printf("stiff remainder: finished passively with %d sub-steps\n", r.substeps);
  } catch (const NumericalError& e) {
    std::printf("stiff remainder: refused: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("sub-steps"), std::string::npos) << e.what();
  }
}
