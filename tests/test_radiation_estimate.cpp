// The transfer fallback (acoustics/radiation_estimate.h): the Kirchhoff estimate against the exact
// pulsating sphere (exact at low and high ka, its own closed form between), the screen's
// calibration on a rigid disc, and synthesis hearing each mode through its map when it has one
// and through the estimate otherwise (synthesis/scene_render.h).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <random>

#include "acoustics/analytic_radiators.h"
#include "acoustics/radiation_estimate.h"
#include "meshes/generators.h"
#include "tests/small_can_modes.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/nonlinear/cubature.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/object_strikes.h"
#include "synthesis/scene_render.h"

using namespace shellsound;
using cd = std::complex<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kC = 343.0, kRho = 1.225;

// One mode whose displacement is `shape(vertex position)`, at angular frequency omega.
ModalModel one_mode(const TriMesh& mesh, bool closed, double omega,
                    const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& shape) {
  ModalModel m;
  m.mesh = mesh;
  m.closed = closed;
  m.eigenvalues = Eigen::VectorXd::Constant(1, omega * omega);
  m.residuals = Eigen::VectorXd::Zero(1);
  RowMatrixX3d phi(mesh.num_vertices(), 3);
  for (int v = 0; v < mesh.num_vertices(); ++v) phi.row(v) = shape(mesh.vertices.row(v).transpose()).transpose();
  m.shapes.push_back(phi);
  return m;
}

// A one-term map whose Ψ_1 is `psi` in every direction (p = h_0(kR) Ψ_1), sampled outside `radius`.
acoustics::FfatModeMap constant_map(double frequency_hz, cd psi, double radius) {
  acoustics::FfatModeMap map;
  map.frequency_hz = frequency_hz;
  map.wavenumber = 2 * kPi * frequency_hz / kC;
  map.theta = acoustics::ffat_theta_grid(5);
  map.phi = acoustics::ffat_phi_grid(8);
  map.psi.push_back(Eigen::MatrixXcd::Constant(5, 8, psi));
  map.radii = {1.1 * radius, 1.2 * radius};
  return map;
}

// A scene of one object (its artifacts made by hand), 8 kHz, one listener at (0.3, -0.4, 0.2) m.
Scene one_object_scene(const std::string& name, double duration) {
  Scene scene;
  scene.sample_rate = 8000;
  scene.duration = duration;
  scene.listeners.push_back(Eigen::Vector3d(0.3, -0.4, 0.2));
  SceneObject spec;
  spec.name = name;
  scene.objects.push_back(spec);
  return scene;
}

// The Kirchhoff far field of a pulsating sphere (u_n = 1) in closed form: with x = ka,
// ψ = -ρω²a²/2 · I(x), I(x) = ∫_{-1}^{1} (1 + μ) e^{-ixμ} dμ = 2 sin x / x + 2i (x cos x - sin x) / x²,
// so its power over the exact 2πa²ρc ω² x²/(1 + x²) is |I|² (1 + x²) / 4: 1 at low and high ka.
double kirchhoff_over_exact_pulsating(double x) {
  const cd I(2 * std::sin(x) / x, 2 * (x * std::cos(x) - std::sin(x)) / (x * x));
  return std::norm(I) * (1 + x * x) / 4;
}

}  // namespace

TEST(RadiationEstimate, PulsatingSphereIsExactAtLowAndHighKaAndTheKirchhoffIntegralBetween) {
  const double a = 0.1;
  const TriMesh sphere = make_icosphere(a, 5);
  acoustics::SphereRadiator exact;
  exact.radius = a;
  exact.displacement = std::sqrt(4 * kPi);  // U Y_0^0 = 1
  const acoustics::Medium air;
  for (const double ka : {0.05, 1.0, 3.0, 20.0}) {
    const double omega = ka * kC / a;
    const ModalModel m = one_mode(sphere, true, omega, [](const Eigen::Vector3d& x) { return Eigen::Vector3d(x.normalized()); });
    const acoustics::RadiationEstimate est(m, Eigen::Vector3d::Zero());
    EXPECT_EQ(est.calibration_db(ka), 0);  // closed bodies are not calibrated
    const double ratio = est.radiation_dampings()[0] / acoustics::exact_radiation_damping(exact, air, omega);
    std::printf("ka %5.2f: estimate / exact d_rad %.5f (closed form %.5f)\n", ka, ratio, kirchhoff_over_exact_pulsating(ka));
    EXPECT_NEAR(ratio / kirchhoff_over_exact_pulsating(ka), 1, 0.01) << ka;
    if (ka < 0.1) {
      EXPECT_NEAR(ratio, 1, 0.01) << ka;
    }
    if (ka > 10) {
      EXPECT_NEAR(ratio, 1, 0.05) << ka;  // tends to 1 (the closed form: 0.967 at ka = 20)
    }
    // The phase reference is the maps' (e^{-iωt}, outgoing e^{ikR}/R about the centre): at low ka
    // the estimate's pressure far away is the exact one, its phase off by the (d·n) term's -ka/3.
    if (ka < 0.1) {
      const Eigen::Vector3d x = 50 * a * Eigen::Vector3d(0.3, -0.4, 0.866).normalized();
      const cd p = est.pressure(0, x), q = acoustics::exact_pressure(exact, air, omega, x);
      EXPECT_NEAR(std::abs(p) / std::abs(q), 1, 1e-2) << p << " " << q;
      EXPECT_NEAR(std::arg(p / q), -ka / 3, 0.1 * ka) << p << " " << q;
    }
  }
}

TEST(RadiationEstimate, ScreensFaceBothWaysAndTheirCalibrationIsTheFittedEdgeLaw) {
  // A rigid disc (radius 0.05 m) moving along its normal: the two-sided Kirchhoff far field on its
  // axis at low ka is -ρω²/(4π) · 2πa², its pattern cos θ, before the calibration.
  const double a = 0.05;
  MeshSize size;
  size.triangles = 2000;
  const TriMesh disc = make_disc(a, size);
  const double ka = 0.2, omega = ka * kC / a;
  const ModalModel m = one_mode(disc, false, omega, [](const Eigen::Vector3d&) { return Eigen::Vector3d(0, 0, 1); });
  const acoustics::RadiationEstimate est(m, Eigen::Vector3d::Zero());
  EXPECT_TRUE(est.two_sided());
  const double x = 0.2313 * ka;
  const double cal = 10 * std::log10(x * x / (1 + x * x)) + 0.2894 * ka + 1.672;
  EXPECT_NEAR(est.calibration_db(ka), cal, 1e-9);
  const double gain = std::pow(10.0, cal / 20), area = kPi * a * a;
  const cd axis = est.far_field(0, Eigen::Vector3d(0, 0, 1));
  EXPECT_NEAR(std::abs(axis) / (kRho * omega * omega / (4 * kPi) * 2 * area * gain), 1, 0.02);
  // Flipping the mesh's orientation changes nothing (u_n (d·n) is invariant); the back lobe is
  // the front's, and broadside is silent.
  TriMesh flipped = disc;
  for (int t = 0; t < flipped.num_triangles(); ++t) std::swap(flipped.triangles(t, 1), flipped.triangles(t, 2));
  const ModalModel mf = one_mode(flipped, false, omega, [](const Eigen::Vector3d&) { return Eigen::Vector3d(0, 0, 1); });
  const acoustics::RadiationEstimate ef(mf, Eigen::Vector3d::Zero());
  EXPECT_NEAR(std::abs(ef.far_field(0, Eigen::Vector3d(0, 0, 1)) - axis), 0, 1e-12 * std::abs(axis));
  EXPECT_NEAR(std::abs(est.far_field(0, Eigen::Vector3d(0, 0, -1))), std::abs(axis), 0.02 * std::abs(axis));
  EXPECT_LT(std::abs(est.far_field(0, Eigen::Vector3d(1, 0, 0))), 0.02 * std::abs(axis));
  // Above the fitted range the drift is held.
  EXPECT_NEAR(est.calibration_db(30) - est.calibration_db(12), 10 * std::log10((0.2313 * 30) * (0.2313 * 30) / (1 + (0.2313 * 30) * (0.2313 * 30))) -
                                                                  10 * std::log10((0.2313 * 12) * (0.2313 * 12) / (1 + (0.2313 * 12) * (0.2313 * 12))),
              1e-9);
}

// Synthesis under "ffat" hears every mode of the object: through its map when it has one, through
// the estimate otherwise, with the full model's modes (a mode without a map is neither dropped nor
// confused with a mapped one).
TEST(RadiationEstimate, SynthesisHearsMappedModesThroughTheirMapsAndTheOthersThroughTheEstimate) {
  const TriMesh sphere = make_icosphere(0.05, 2);
  ModalModel m;
  m.mesh = sphere;
  m.closed = true;
  m.material.mass_damping = 3;
  const double f[3] = {500, 900, 1400};
  m.eigenvalues.resize(3);
  m.residuals = Eigen::VectorXd::Zero(3);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (int i = 0; i < 3; ++i) {
    m.eigenvalues[i] = std::pow(2 * kPi * f[i], 2);
    RowMatrixX3d phi(sphere.num_vertices(), 3);
    for (int v = 0; v < sphere.num_vertices(); ++v) phi.row(v) << g(rng), g(rng), g(rng);
    m.shapes.push_back(phi);
  }
  // Mode 1's map: Ψ_1 constant, p = h_0(kR) Ψ_1.
  auto maps = std::make_shared<acoustics::FfatMaps>();
  maps->bounding_radius = 0.05;
  const acoustics::FfatModeMap map = constant_map(f[1], cd(2e3, 1e3), 0.05);
  maps->modes.push_back(map);
  maps->radiation_damping.push_back(7.0);

  const Scene scene = one_object_scene("sphere", 0.05);
  ObjectArtifacts o;
  o.spec = &scene.objects[0];
  o.model = std::make_shared<ModalModel>(m);
  o.transfer = "ffat";
  o.mapped = {1};
  o.maps = maps;
  auto estimate = std::make_shared<acoustics::RadiationEstimate>(m, Eigen::Vector3d::Zero());
  o.estimate = estimate;
  o.estimate_damping = Eigen::Vector3d(0.5, 0.25, 0.125);
  ObjectStrike strike;
  strike.time = 0.001;
  strike.vertex = 4;
  strike.J = Eigen::Vector3d(0.2, 0.1, 1) * 1e-3;
  o.strikes.push_back(strike);
  SceneResult result;
  render_scene(scene, {&o}, {ObjectSummary{}}, result);
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_EQ(result.objects[0].modes, 3);
  EXPECT_EQ(result.objects[0].modes_mapped, 1);

  // The same sound by hand.
  const Eigen::Vector3d x = scene.listeners[0];
  Eigen::VectorXcd c(3);
  c << estimate->pressure(0, x), map.pressure(x), estimate->pressure(2, x);
  ModalOscillators osc;
  osc.lambda = m.eigenvalues;
  osc.damping = Eigen::Vector3d(3 + 0.5, 3 + 7.0, 3 + 0.125);  // the map's d_rad for mode 1, the estimate's for the others
  osc.sample_rate = scene.sample_rate;
  const std::vector<double> want = synthesize_linear(osc, modal_impulses(o.strikes, m), c, scene.num_samples());
  const std::vector<double>& got = result.channels.at(0);
  ASSERT_EQ(got.size(), want.size());
  double err = 0, norm = 0;
  for (size_t s = 0; s < want.size(); ++s) err = std::max(err, std::abs(got[s] - want[s])), norm = std::max(norm, std::abs(want[s]));
  EXPECT_GT(norm, 0);
  EXPECT_LT(err, 1e-12 * norm);
  // Mapped as mode 0 instead, the sound changes: the map belongs to the mode it names.
  o.mapped = {0};
  SceneResult other;
  render_scene(scene, {&o}, {ObjectSummary{}}, other);
  double diff = 0;
  for (size_t s = 0; s < want.size(); ++s) diff = std::max(diff, std::abs(other.channels[0][s] - want[s]));
  EXPECT_GT(diff, 1e-3 * norm);
}

// A nonlinear object whose maps cover only some of its modes (here not mode 0, one of the modes
// the cubature couples): the cubature and the oscillators are both the model's first r modes, and
// each mode is heard through its map or the estimate. Its maps are made to equal the estimate at
// the listener, so the sound must equal the estimate-only render's: a render that took the first r
// of the mapped modes instead would couple other modes (or refuse the rule).
TEST(RadiationEstimate, NonlinearObjectWithSomeModesMappedCouplesTheModelsFirstModes) {
  const ModalModel m = testing_helpers::small_can_modes(400, 6);
  const int r = 4;
  CubatureOptions co;
  co.max_points = 40;
  co.poses = 30;
  co.holdout_poses = 10;
  co.progress = false;
  CubatureRule rule = train_cubature(m, cubature_basis(m, r, 2), co);
  rule.derivative_source_modes = 2;

  const Scene scene = one_object_scene("can", 0.04);
  const Eigen::Vector3d center = bounding_sphere(m.mesh).center;
  auto estimate = std::make_shared<acoustics::RadiationEstimate>(m, center);
  const Eigen::VectorXd d_rad = estimate->radiation_dampings();

  ObjectArtifacts o;
  o.spec = &scene.objects[0];
  o.model = std::make_shared<ModalModel>(m);
  o.estimate = estimate;
  o.estimate_damping = d_rad;
  o.nonlinear = true;
  o.cubature = std::make_shared<CubatureRule>(rule);
  o.nonlinear_modes = r;
  ObjectStrike strike;
  strike.time = 0.002;
  strike.vertex = 7;
  strike.J = m.mesh.vertices.row(7).normalized().transpose() * -5e-3;
  o.strikes.push_back(strike);

  o.transfer = "estimate";
  SceneResult alone;
  render_scene(scene, {&o}, {ObjectSummary{}}, alone);

  // Maps for modes 1, 3 and 5 equal to the estimate at the listener: Ψ_1 = p / h_0(kR).
  auto maps = std::make_shared<acoustics::FfatMaps>();
  maps->center = center;
  maps->bounding_radius = bounding_sphere(m.mesh).radius;
  const Eigen::Vector3d x = scene.listeners[0];
  const double R = (x - center).norm();
  for (const int i : {1, 3, 5}) {
    const double kR = 2 * kPi * m.frequency_hz(i) / kC * R;
    const cd h0 = std::exp(cd(0, kR)) / cd(0, kR);
    maps->modes.push_back(constant_map(m.frequency_hz(i), estimate->pressure(i, x) / h0, maps->bounding_radius));
    maps->radiation_damping.push_back(d_rad[i]);
  }
  o.transfer = "ffat";
  o.mapped = {1, 3, 5};
  o.maps = maps;
  SceneResult mixed;
  render_scene(scene, {&o}, {ObjectSummary{}}, mixed);
  EXPECT_EQ(mixed.objects[0].modes, 6);
  EXPECT_EQ(mixed.objects[0].modes_mapped, 3);
  EXPECT_GT(mixed.objects[0].derivative_coordinates, 0);
  const std::vector<double>&a = alone.channels.at(0), &b = mixed.channels.at(0);
  double err = 0, norm = 0;
  for (size_t s = 0; s < a.size(); ++s) err = std::max(err, std::abs(a[s] - b[s])), norm = std::max(norm, std::abs(a[s]));
  EXPECT_GT(norm, 0);
  EXPECT_LT(err, 1e-9 * norm);
}
