// Linear modal synthesis, the listener sum, WAV output and scene files (synthesis-core issue).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "acoustics/analytic_radiators.h"
#include "acoustics/spherical_functions.h"
#include "acoustics/ffat_map.h"
#include "acoustics/source_hash.h"
#include "acoustics/transfer.h"
#include "common/error.h"
#include "meshes/generators.h"
#include "modal/material.h"
#include "modal/modal_model.h"
#include "modal/object_modes.h"
#include "synthesis/audio_file.h"
#include "synthesis/listener_transfer.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/object_dynamics.h"
#include "synthesis/scene.h"
#include "synthesis/synth.h"

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

using namespace shellsound;
using cplx = std::complex<double>;
namespace fs = std::filesystem;

namespace {

double max_abs(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m = std::max(m, std::abs(v));
  return m;
}
double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// A damped sinusoid y_n = A e^{-σ t_n} sin(ω t_n + ϕ) fitted to samples: a single mode obeys
// y_n = a y_{n-1} + b y_{n-2} exactly, so (a, b) by least squares give z = e^{(-σ ± iω)/fs}, then
// the amplitude and phase by linear least squares on e^{-σt} cos ωt, e^{-σt} sin ωt.
struct DampedSinusoid {
  double omega, sigma, amplitude, phase;
};
DampedSinusoid fit_damped_sinusoid(const std::vector<double>& y, int first, double fs) {
  const int n = int(y.size()) - first;
  Eigen::MatrixXd A(n - 2, 2);
  Eigen::VectorXd rhs(n - 2);
  for (int k = 2; k < n; ++k) {
    A(k - 2, 0) = y[size_t(first + k - 1)];
    A(k - 2, 1) = y[size_t(first + k - 2)];
    rhs[k - 2] = y[size_t(first + k)];
  }
  const Eigen::Vector2d ab = A.colPivHouseholderQr().solve(rhs);
  const double r2 = -ab[1], cos_t = ab[0] / (2 * std::sqrt(r2));
  DampedSinusoid f;
  f.sigma = -0.5 * std::log(r2) * fs;
  f.omega = std::acos(cos_t) * fs;
  Eigen::MatrixXd B(n, 2);
  Eigen::VectorXd v(n);
  for (int k = 0; k < n; ++k) {
    const double t = double(first + k) / fs, e = std::exp(-f.sigma * t);
    B(k, 0) = e * std::sin(f.omega * t);
    B(k, 1) = e * std::cos(f.omega * t);
    v[k] = y[size_t(first + k)];
  }
  const Eigen::Vector2d c = B.colPivHouseholderQr().solve(v);
  f.amplitude = std::hypot(c[0], c[1]);
  f.phase = std::atan2(c[1], c[0]);
  return f;
}

// A hand-made modal model: one triangle's three vertices, `shapes` given.
ModalModel tiny_model(const Eigen::VectorXd& lambda, const std::vector<RowMatrixX3d>& shapes) {
  ModalModel m;
  m.mesh.vertices.resize(3, 3);
  m.mesh.vertices << 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0;
  m.mesh.triangles.resize(1, 3);
  m.mesh.triangles << 0, 1, 2;
  m.material = load_material("steel");
  m.material.thickness = 1e-3;
  m.eigenvalues = lambda;
  m.residuals = Eigen::VectorXd::Zero(lambda.size());
  m.shapes = shapes;
  return m;
}

ModalOscillators random_oscillators(int r, std::mt19937& rng) {
  std::uniform_real_distribution<double> f(40, 20000), xi(1e-4, 2e-2);
  ModalOscillators o;
  o.lambda.resize(r);
  o.damping.resize(r);
  for (int i = 0; i < r; ++i) {
    const double w = 2 * M_PI * f(rng);
    o.lambda[i] = w * w;
    o.damping[i] = 2 * xi(rng) * w;
  }
  return o;
}

}  // namespace

TEST(LinearSynthesis, FastKernelEqualsTheClosedForm) {
  std::mt19937 rng(3);
  ModalOscillators o = random_oscillators(37, rng);  // not a multiple of the 16-mode groups
  o.lambda[5] = std::pow(2 * M_PI * 30000, 2);      // above Nyquist: silent in both
  std::normal_distribution<double> g;
  std::vector<ModalImpulse> imp(3);
  const double times[3] = {0.0, 0.01234567, 0.0123457};  // a sample boundary, two sub-sample times
  for (int j = 0; j < 3; ++j) {
    imp[size_t(j)].time = times[j];
    imp[size_t(j)].modal = Eigen::VectorXd::NullaryExpr(37, [&]() { return g(rng); });
  }
  Eigen::VectorXcd c = Eigen::VectorXcd::NullaryExpr(37, [&]() { return cplx(g(rng), g(rng)); });
  const int n = 4000;
  const auto ref = synthesize_linear_reference(o, imp, c, n);
  // Every kernel variant this CPU can run (AVX-512, AVX2+FMA, baseline x86-64).
  for (const char* kernel : {"", "avx2", "generic"}) {
    if (*kernel) setenv("SHELLSOUND_LINEAR_KERNEL", kernel, 1);
    const auto fast = synthesize_linear(o, imp, c, n);
    unsetenv("SHELLSOUND_LINEAR_KERNEL");
    EXPECT_LE(max_abs_diff(fast, ref), 1e-11 * max_abs(ref)) << "kernel " << (*kernel ? kernel : "widest");
  }
  EXPECT_FALSE(modes_that_cannot_ring(o)[5].empty());
  EXPECT_TRUE(modes_that_cannot_ring(o)[0].empty());
}

// The whole forcing path for one mode: impact impulse J at a vertex -> modal impulse φ(v)·J ->
// Rayleigh damping from the material -> listener transfer -> samples; the fitted sinusoid gives
// back ω_d = ω sqrt(1 − ξ²), the decay d/2 and the amplitude |c| J φ(v)/ω_d.
TEST(LinearSynthesis, OneModeFromTheSamplesMatchesFrequencyDecayAndAmplitude) {
  const double w = 2 * M_PI * 1234.5;
  RowMatrixX3d phi(3, 3);
  phi << 0, 0, 0.8, 0.3, -0.2, 1.5, 0, 0, 0;
  ModalModel m = tiny_model(Eigen::VectorXd::Constant(1, w * w), {phi});
  m.material.mass_damping = 6.0;
  m.material.stiffness_damping = 2e-7;
  const Eigen::Vector3d J(0.002, 0.001, -0.01);
  SceneImpact imp;
  imp.object = "x";
  imp.time = 0.0101;
  imp.vertex = 1;
  imp.impulse = J;
  ObjectDynamicsOptions opt;
  opt.transfer = TransferModel::monopole;
  const Eigen::Vector3d listener(0.5, 0.2, 0.3);
  const ObjectDynamics d = build_object_dynamics(m, nullptr, listener, 48000, {imp}, opt);
  const auto y = render_object(d, 48000);
  const double dmp = 6.0 + 2e-7 * w * w, wd = std::sqrt(w * w - dmp * dmp / 4);
  const double c_abs = std::abs(d.transfer[0]);
  EXPECT_NEAR(c_abs, (w / 343.0) / (listener - Eigen::Vector3d(0.05, 0.05, 0)).norm(), 1e-12 * c_abs);
  const DampedSinusoid f = fit_damped_sinusoid(y, 600, 48000);
  std::printf("fitted/expected - 1: omega_d %.2e, decay %.2e\n", f.omega / wd - 1, f.sigma / (dmp / 2) - 1);
  EXPECT_NEAR(f.omega / wd, 1, 1e-4);
  EXPECT_NEAR(f.sigma / (dmp / 2), 1, 1e-4);
  // The fit's amplitude refers to t = 0; the response starts at t0 with c J_1/ω_d.
  const double J1 = phi.row(1).dot(J.transpose());
  EXPECT_NEAR(f.amplitude * std::exp(-f.sigma * imp.time) / (c_abs * std::abs(J1) / wd), 1, 1e-4);
  for (int n = 0; n < int(std::floor(imp.time * 48000)); ++n) EXPECT_EQ(y[size_t(n)], 0.0);  // silence before
}

// Phase-correct sum (docs/theory.md §0): flipping an eigenvector's sign, or rotating a degenerate pair,
// changes the maps by the same transformation, and the sound not at all. The magnitude form
// Σ|c_i| q_i does change (which is why it is only an option).
TEST(LinearSynthesis, SignFlipAndDegenerateRotationLeaveTheSoundUnchanged) {
  const double w1 = 2 * M_PI * 500, w2 = 2 * M_PI * 777;
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  auto random_shape = [&]() { return RowMatrixX3d(RowMatrixX3d::NullaryExpr(3, 3, [&]() { return g(rng); })); };
  std::vector<RowMatrixX3d> shapes = {random_shape(), random_shape(), random_shape()};
  const Eigen::Vector3d lam(w1 * w1, w1 * w1, w2 * w2);  // modes 0, 1 degenerate
  // Maps: one term, Ψ_1 constant over directions and linear in the mode (as a solve is).
  auto maps_for = [&](const std::vector<cplx>& psi) {
    acoustics::FfatMaps maps;
    maps.center = Eigen::Vector3d(0.05, 0.05, 0);
    maps.bounding_radius = 0.08;
    for (size_t i = 0; i < psi.size(); ++i) {
      acoustics::FfatModeMap mm;
      mm.frequency_hz = std::sqrt(lam[int(i)]) / (2 * M_PI);
      mm.wavenumber = std::sqrt(lam[int(i)]) / 343.0;
      mm.theta = acoustics::ffat_theta_grid(3);
      mm.phi = acoustics::ffat_phi_grid(4);
      mm.psi = {Eigen::MatrixXcd::Constant(3, 4, psi[i])};
      mm.radii = {0.1, 0.2};
      maps.modes.push_back(mm);
      maps.radiation_damping.push_back(0.5);
    }
    return maps;
  };
  const std::vector<cplx> psi = {cplx(1, 2), cplx(-0.5, 0.3), cplx(0.2, -1)};
  SceneImpact imp;
  imp.time = 0.001;
  imp.vertex = 2;
  imp.impulse = Eigen::Vector3d(0, 0.003, -0.01);
  const Eigen::Vector3d listener(0.4, -0.3, 0.2);
  auto render = [&](const std::vector<RowMatrixX3d>& s, const std::vector<cplx>& p, ListenerSum sum) {
    const ModalModel m = tiny_model(lam, s);
    const acoustics::FfatMaps maps = maps_for(p);
    ObjectDynamicsOptions opt;
    opt.sum = sum;
    return render_object(build_object_dynamics(m, &maps, listener, 44100, {imp}, opt), 8000);
  };
  const auto base = render(shapes, psi, ListenerSum::phase_correct);
  // Flip mode 2.
  auto s2 = shapes;
  s2[2] = -s2[2];
  auto p2 = psi;
  p2[2] = -p2[2];
  const auto flipped = render(s2, p2, ListenerSum::phase_correct);
  EXPECT_LE(max_abs_diff(base, flipped), 1e-12 * max_abs(base));
  // Rotate the degenerate pair by 0.7 rad.
  const double c = std::cos(0.7), s = std::sin(0.7);
  auto s3 = shapes;
  s3[0] = c * shapes[0] + s * shapes[1];
  s3[1] = -s * shapes[0] + c * shapes[1];
  auto p3 = psi;
  p3[0] = c * psi[0] + s * psi[1];
  p3[1] = -s * psi[0] + c * psi[1];
  const auto rotated = render(s3, p3, ListenerSum::phase_correct);
  EXPECT_LE(max_abs_diff(base, rotated), 1e-12 * max_abs(base));
  // The magnitude form is not invariant.
  const auto mag = render(shapes, psi, ListenerSum::magnitude);
  const auto mag_flipped = render(s2, p2, ListenerSum::magnitude);
  EXPECT_GT(max_abs_diff(mag, mag_flipped), 1e-3 * max_abs(mag));
}

namespace {

// A v1 scene of a sphere's modal model `m` with its standard-preset maps (both written into dir):
// one impulse of `radial` N·s along the outward normal (negative: inward) at `vertex` at `time`,
// one listener.
Scene sphere_scene_with_maps(const fs::path& dir, const ModalModel& m, double duration, double time, int vertex,
                             double radial, const Eigen::Vector3d& listener) {
  const std::string modes = (dir / "s.modes.h5").string(), ffat = (dir / "s.ffat.h5").string();
  write_modal_model(m, modes);
  acoustics::TransferOptions to;
  to.preset = acoustics::transfer_preset("standard");
  acoustics::run_transfer(modes, ffat, to);
  Scene scene;
  scene.path = (dir / "scene.json").string();
  scene.sample_rate = 44100;
  scene.duration = duration;
  SceneObject obj;
  obj.name = "sphere";
  obj.modes = modes;
  obj.ffat = ffat;
  obj.transfer = "ffat";
  scene.objects = {obj};
  SceneImpact imp;
  imp.object = "sphere";
  imp.time = time;
  imp.vertex = vertex;
  imp.impulse = radial * m.mesh.vertices.row(vertex).normalized().transpose();
  scene.impacts = {imp};
  scene.listeners = {listener};
  return scene;
}

}  // namespace

// Calibrated end to end: a pulsating-sphere "mode" (uniform radial displacement U0 on a
// 19220-triangle geodesic sphere) through `transfer` (standard preset) and synthesis gives the
// exact pressure Re{p_exact(x) q̂(t)} at the listener to 1e-3.
TEST(LinearSynthesis, PulsatingSphereGivesTheExactPressureAtTheListener) {
  const fs::path dir = fs::temp_directory_path() / ("shellsound_synth_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const double a = 0.1, U0 = 0.3, ka = 1.0, c0 = 343.0;
  const double w = ka / a * c0;
  ModalModel m;
  m.mesh = make_geodesic_sphere(a, 31);
  m.closed = true;
  m.material = load_material("steel");
  m.material.thickness = 1e-3;
  m.material.mass_damping = 3.0;
  m.material.stiffness_damping = 0;
  m.eigenvalues = Eigen::VectorXd::Constant(1, w * w);
  m.residuals = Eigen::VectorXd::Zero(1);
  RowMatrixX3d phi(m.mesh.num_vertices(), 3);
  for (int v = 0; v < m.mesh.num_vertices(); ++v) phi.row(v) = U0 * m.mesh.vertices.row(v).normalized();
  m.shapes = {phi};
  const Scene scene = sphere_scene_with_maps(dir, m, 0.05, 0.003, 17, -0.01, Eigen::Vector3d(0.4, 0.25, -0.3));
  const acoustics::FfatMaps maps = acoustics::read_ffat_file(scene.objects[0].ffat);
  const SceneImpact& imp = scene.impacts[0];
  const std::vector<double> y = render_scene(scene);

  acoustics::SphereRadiator sphere;
  sphere.radius = a;
  sphere.n = 0;
  sphere.displacement = U0 * std::sqrt(4 * M_PI);  // U0 = U Y_0^0
  const cplx p = acoustics::exact_pressure(sphere, acoustics::Medium{}, w, scene.listeners[0]);
  const double d = 3.0 + maps.radiation_damping[0], wd = std::sqrt(w * w - d * d / 4);
  const double J1 = phi.row(17).dot(imp.impulse.transpose());
  std::vector<double> exact(y.size(), 0.0);
  for (size_t n = 0; n < y.size(); ++n) {
    const double t = double(n) / 44100 - imp.time;
    if (t >= 0) exact[n] = (p * cplx(0, J1 / wd) * std::exp(cplx(-d / 2, -wd) * t)).real();
  }
  std::printf("pulsating sphere ka %.1f: max |p_synth - p_exact| / max |p_exact| = %.3g\n", ka,
              max_abs_diff(y, exact) / max_abs(exact));
  EXPECT_LE(max_abs_diff(y, exact), 1e-3 * max_abs(exact));
  fs::remove_all(dir);
}

// The level is physical with the object's own modes: a thin sphere's first modes (the degree-2
// quintuplet; of a soft plastic, so that they ring at ka near 1, not near 11 as steel's do, where
// the maps cost minutes) and their maps, one ideal impulse. The reference
// expands each mode's normal displacement in real spherical harmonics (degree <= 8, vertex-area
// quadrature) and radiates each term exactly, with the exact radiation damping in exact damped
// oscillators; the rendered sound must match within 3 % (relative L2 of the waveform).
TEST(LinearSynthesis, SphereShellModesThroughTheirMapsGiveTheExactSphereRadiation) {
  const fs::path dir = fs::temp_directory_path() / ("shellsound_sphere_modes_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const double a = 0.1;
  const TriMesh mesh = make_geodesic_sphere(a, 16);  // 5,120 triangles: the transfer's sphere path
  Material steel = load_material("steel");  // its damping; a soft plastic's stiffness and density
  steel.youngs_modulus = 5e8, steel.poisson_ratio = 0.35, steel.density = 1000, steel.thickness = 2e-3;
  ObjectModesOptions opt;
  opt.solve.num_modes = 5;
  const ModalModel m = compute_object_modes(mesh, true, steel, opt);
  const Scene scene = sphere_scene_with_maps(dir, m, 0.03, 0.002, 17, -1e-3, Eigen::Vector3d(0.45, 0.3, -0.35));
  const SceneImpact& imp = scene.impacts[0];
  const std::vector<double> y = render_scene(scene);

  // Vertex areas on the sphere (a third of each triangle's) for the harmonic projection.
  Eigen::VectorXd area = Eigen::VectorXd::Zero(mesh.num_vertices());
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d p0 = mesh.vertices.row(mesh.triangles(t, 0)), p1 = mesh.vertices.row(mesh.triangles(t, 1)),
                          p2 = mesh.vertices.row(mesh.triangles(t, 2));
    for (int k = 0; k < 3; ++k) area[mesh.triangles(t, k)] += (p1 - p0).cross(p2 - p0).norm() / 6;
  }
  area *= 4 * M_PI * a * a / area.sum();
  const acoustics::Medium air;
  const int n_max = 8;
  std::vector<double> exact(y.size(), 0.0);
  for (int i = 0; i < m.num_modes(); ++i) {
    const double w = std::sqrt(m.eigenvalues[i]);
    cplx p = 0;
    double power = 0;
    for (int n = 0; n <= n_max; ++n)
      for (int mm = -n; mm <= n; ++mm) {
        double c = 0;
        for (int v = 0; v < mesh.num_vertices(); ++v) {
          const Eigen::Vector3d x = mesh.vertices.row(v).transpose(), u = x.normalized();
          const double un = m.shapes[size_t(i)].row(v).dot(u.transpose());
          c += area[v] / (a * a) * un *
               acoustics::real_spherical_harmonic(n, mm, std::acos(std::clamp(u.z(), -1.0, 1.0)), std::atan2(u.y(), u.x()));
        }
        acoustics::SphereRadiator s;
        s.n = n, s.m = mm, s.radius = a, s.displacement = c;
        p += acoustics::exact_pressure(s, air, w, scene.listeners[0]);
        power += acoustics::exact_radiated_power(s, air, w);
      }
    const double d = steel.mass_damping + steel.stiffness_damping * w * w + 2 * power / (w * w);
    const double wd = std::sqrt(w * w - d * d / 4);
    const double J = m.shapes[size_t(i)].row(17).dot(imp.impulse.transpose());
    std::printf("mode %d: %.1f Hz, ka %.2f, d_rad exact %.4g 1/s\n", i, w / (2 * M_PI), w / 343.0 * a, 2 * power / (w * w));
    for (size_t k = 0; k < y.size(); ++k) {
      const double t = double(k) / scene.sample_rate - imp.time;
      if (t >= 0) exact[k] += (p * cplx(0, J / wd) * std::exp(cplx(-d / 2, -wd) * t)).real();
    }
  }
  double err = 0, norm = 0;
  for (size_t k = 0; k < y.size(); ++k) err += (y[k] - exact[k]) * (y[k] - exact[k]), norm += exact[k] * exact[k];
  std::printf("sphere shell modes: relative L2 of the waveform %.3g (peak %.3g Pa)\n", std::sqrt(err / norm), max_abs(exact));
  EXPECT_GT(norm, 0);
  EXPECT_LT(std::sqrt(err / norm), 0.03);
  fs::remove_all(dir);
}

TEST(AudioFile, FloatWavKeepsPascalsBeyondOneAndRefusesNonFinite) {
  const fs::path dir = fs::temp_directory_path() / ("shellsound_wav_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "x.wav").string();
  std::vector<double> s = {0.0, 3.5, -12.25, 1e-6, 0.1};
  write_wav(path, s, 48000);
  const WavData w = read_wav(path);
  EXPECT_EQ(w.sample_rate, 48000);
  ASSERT_EQ(w.samples.size(), s.size());
  for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(w.samples[i], s[i], 1e-7 * std::abs(s[i]));
  s[2] = std::nan("");
  const std::string bad = (dir / "bad.wav").string();
  EXPECT_THROW(write_wav(bad, s, 48000), NumericalError);
  EXPECT_FALSE(fs::exists(bad));
  fs::remove_all(dir);
}

// ---- scene files: every mistake names its JSON path, and nothing is written ----

class SceneErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shellsound_scene_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    RowMatrixX3d phi(3, 3);
    phi << 0, 0, 1, 0, 0, 0.5, 0, 0, 0.2;
    write_modal_model(tiny_model(Eigen::VectorXd::Constant(1, std::pow(2 * M_PI * 440, 2)), {phi}),
                      (dir_ / "t.modes.h5").string());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string scene(const std::string& impacts, const std::string& extra = "", const std::string& object_extra = "") {
    return "{\"sample_rate\": 44100, \"duration\": 0.2" + extra +
           ", \"objects\": [{\"name\": \"t\", \"modes\": \"t.modes.h5\"" + object_extra + "}], \"impacts\": [" +
           impacts + "], \"listener\": {\"position\": [0.5, 0, 0.3]}}";
  }
  // Runs `shellsound synth` on the text; returns (exit code, stderr) and checks no WAV appeared.
  std::pair<int, std::string> synth(const std::string& text) {
    std::ofstream(dir_ / "s.json") << text;
    const std::string out = (dir_ / "out.wav").string(), err = (dir_ / "err.txt").string();
    const int status = std::system((std::string(SHELLSOUND_BINARY) + " synth " + (dir_ / "s.json").string() + " -o " +
                                    out + " >/dev/null 2>" + err)
                                       .c_str());
    std::stringstream ss;
    ss << std::ifstream(err).rdbuf();
    if (WEXITSTATUS(status) != 0) {
      EXPECT_FALSE(fs::exists(out)) << text;
    }
    return {WEXITSTATUS(status), ss.str()};
  }
  void expect_refused(const std::string& text, std::initializer_list<const char*> words) {
    const auto [code, err] = synth(text);
    EXPECT_NE(code, 0) << text;
    for (const char* w : words) EXPECT_NE(err.find(w), std::string::npos) << "missing '" << w << "' in: " << err;
    EXPECT_NE(err.find("fix:"), std::string::npos) << err;
  }
  fs::path dir_;
};

TEST_F(SceneErrors, AGoodSceneWritesAWav) {
  const auto [code, err] = synth(scene("{\"object\": \"t\", \"time\": 0.01, \"vertex\": 1, \"impulse\": [0, 0, -0.01]}"));
  ASSERT_EQ(code, 0) << err;
  const WavData w = read_wav((dir_ / "out.wav").string());
  EXPECT_EQ(w.sample_rate, 44100);
  EXPECT_EQ(w.samples.size(), size_t(0.2 * 44100));
  EXPECT_GT(max_abs(w.samples), 0);
}
TEST_F(SceneErrors, UnknownKeyNamesItsPath) {
  expect_refused(scene("{\"object\": \"t\", \"time\": 0.01, \"vertex\": 1, \"impulse\": [0, 0, -0.01], \"force\": 3}"),
                 {"/impacts/0", "unknown key 'force'"});
  expect_refused(scene("", ", \"samplerate\": 48000"), {"unknown key 'samplerate'"});
}
TEST_F(SceneErrors, ImpactAfterTheEnd) {
  expect_refused(scene("{\"object\": \"t\", \"time\": 0.5, \"vertex\": 1, \"impulse\": [0, 0, -0.01]}"),
                 {"/impacts/0/time", "outside the sound"});
}
TEST_F(SceneErrors, SampleRateZero) {
  expect_refused("{\"sample_rate\": 0, \"objects\": [{\"name\": \"t\", \"modes\": \"t.modes.h5\"}], \"impacts\": [], "
                 "\"listener\": {\"position\": [0.5, 0, 0.3]}}",
                 {"/sample_rate", "44100"});
}
TEST_F(SceneErrors, VertexOutOfRange) {
  expect_refused(scene("{\"object\": \"t\", \"time\": 0.01, \"vertex\": 3, \"impulse\": [0, 0, -0.01]}"),
                 {"/impacts/0/vertex", "out of range"});
}
TEST_F(SceneErrors, BrokenJsonAndWrongTypes) {
  expect_refused("{\"objects\": [", {"not valid JSON"});
  expect_refused(scene("{\"object\": \"t\", \"time\": \"soon\", \"vertex\": 1, \"impulse\": [0, 0, -0.01]}"),
                 {"/impacts/0/time", "expected a number"});
  expect_refused(scene("{\"object\": \"u\", \"time\": 0.01, \"vertex\": 1, \"impulse\": [0, 0, -0.01]}"),
                 {"/impacts/0/object", "no object named 'u'"});
}
TEST_F(SceneErrors, MapsOfAnotherModelAreRefused) {
  // Maps whose source hash is another model's.
  acoustics::FfatMaps maps;
  maps.bounding_radius = 0.08;
  maps.center = Eigen::Vector3d(0.05, 0.05, 0);
  acoustics::FfatModeMap mm;
  mm.frequency_hz = 440;
  mm.wavenumber = 2 * M_PI * 440 / 343.0;
  mm.theta = acoustics::ffat_theta_grid(3);
  mm.phi = acoustics::ffat_phi_grid(4);
  mm.psi = {Eigen::MatrixXcd::Constant(3, 4, cplx(1, 0))};
  mm.radii = {0.1, 0.2};
  maps.modes = {mm};
  maps.radiation_damping = {0.1};
  maps.source_modes_sha256 = std::string(64, 'a');
  acoustics::write_ffat_file(maps, (dir_ / "t.ffat.h5").string());
  expect_refused(scene("{\"object\": \"t\", \"time\": 0.01, \"vertex\": 1, \"impulse\": [0, 0, -0.01]}", "",
                       ", \"ffat\": \"t.ffat.h5\""),
                 {"t.ffat.h5"});
}

// A listener inside a map's innermost sample radius (a non-spherical object's maps may start well
// beyond its bounding sphere) is warned about: the terms extrapolate there. Beyond it, no warning;
// inside the bounding sphere, an error.
TEST(ListenerTransfer, ListenerInsideTheMapsInnermostRadiusIsWarnedAbout) {
  ModalModel model;
  model.eigenvalues = Eigen::VectorXd::Constant(1, std::pow(2 * M_PI * 500.0, 2));
  acoustics::FfatMaps maps;
  maps.bounding_radius = 0.1;
  acoustics::FfatModeMap m;
  m.frequency_hz = 500;
  m.wavenumber = 2 * M_PI * 500 / maps.sound_speed;
  m.theta = acoustics::ffat_theta_grid(3);
  m.phi = acoustics::ffat_phi_grid(4);
  m.psi.assign(1, Eigen::MatrixXcd::Ones(3, 4));
  m.radii = {0.2, 0.4, 0.8};
  maps.modes.push_back(m);
  std::ostringstream log;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log);
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  auto c_near = listener_transfer(model, &maps, TransferModel::ffat, ListenerSum::phase_correct,
                                  Eigen::Vector3d(0.15, 0, 0), AirProperties());
  const std::string transfer_log = log.str();  // the transfer itself stays quiet (called per block)
  warn_if_listener_inside_maps(maps, Eigen::Vector3d(0.15, 0, 0));
  const std::string near_log = log.str();
  log.str("");
  auto c_far = listener_transfer(model, &maps, TransferModel::ffat, ListenerSum::phase_correct,
                                 Eigen::Vector3d(0, 0.5, 0), AirProperties());
  warn_if_listener_inside_maps(maps, Eigen::Vector3d(0, 0.5, 0));
  const std::string far_log = log.str();
  EXPECT_THROW(listener_transfer(model, &maps, TransferModel::ffat, ListenerSum::phase_correct,
                                 Eigen::Vector3d(0, 0, 0.05), AirProperties()),
               InputError);
  spdlog::set_default_logger(previous);
  EXPECT_TRUE(transfer_log.empty()) << transfer_log;
  EXPECT_NE(near_log.find("inside the innermost sample radius of 1 of 1"), std::string::npos) << near_log;
  EXPECT_NE(near_log.find("beyond 0.2 m"), std::string::npos) << near_log;
  EXPECT_TRUE(far_log.empty()) << far_log;
  // p = h_0(kR) Ψ_1 with Ψ_1 = 1.
  const double k = m.wavenumber;
  EXPECT_NEAR(std::abs(c_far[0]), 1 / (k * 0.5), 1e-12);
  EXPECT_NEAR(std::abs(c_near[0]), 1 / (k * 0.15), 1e-12);
}
