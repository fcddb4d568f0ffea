// Rigid-body drops with Bullet (synthesis/drop_simulation.h): the exact shell inertia against
// closed forms; the momentum balance of a dropped, spinning bowl and can (contact impulses +
// gravity = momentum change, linear and angular about the COM); bit-identical reruns for a seed;
// a drop turned 90° exciting other modes of the shell; bad input refused.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

#include "common/error.h"
#include "meshes/generators.h"
#include "modal/shell_modes.h"
#include "synthesis/drop_simulation.h"

namespace shellsound {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSteelAreaDensity = 7850 * 0.5e-3;  // kg/m^2: 0.5 mm steel

TriMesh coarse(const char* shape) {
  MeshSize size;
  size.triangles = 1500;
  if (std::string(shape) == "bowl") return make_bowl(0.08, 0.05, size);
  return make_can(0.05, 0.12, size);
}

// ---------------------------------------------------------------------------------------------
// (1) Inertia of a uniform triangle surface
// ---------------------------------------------------------------------------------------------

TEST(ShellInertia, SphereIsTwoThirdsMRSquared) {
  // The icosphere is inscribed in the sphere: its triangles lie inside radius R by O(h²), so the
  // moments fall short of 2/3 m R² by about that much (5120 triangles: edge 0.06 R).
  const double R = 0.1;
  const TriMesh mesh = make_icosphere(R, 4);
  const RigidBodyInertia I = shell_inertia(mesh, kSteelAreaDensity);
  EXPECT_NEAR(I.mass / (kSteelAreaDensity * surface_area(mesh)), 1.0, 1e-12);
  EXPECT_LE(I.center_of_mass.norm(), 1e-12 * R);
  const double exact = 2.0 / 3.0 * I.mass * R * R;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I.inertia);
  std::printf("sphere: principal moments / (2/3 m R^2) = %.6f %.6f %.6f\n", eig.eigenvalues()(0) / exact,
              eig.eigenvalues()(1) / exact, eig.eigenvalues()(2) / exact);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(eig.eigenvalues()(k) / exact, 1.0, 3e-3);
  // Isotropic to rounding: the icosphere has the icosahedron's symmetry.
  EXPECT_LE((eig.eigenvalues().maxCoeff() - eig.eigenvalues().minCoeff()) / exact, 1e-10);
}

TEST(ShellInertia, PlateIsExactOnAnyTriangulation) {
  // The moments are quadratic and integrated exactly per triangle, so an unstructured mesh of the
  // rectangle gives m b²/12, m a²/12, m (a² + b²)/12 to rounding. Lumping thirds of each
  // triangle's mass at its vertices would be O(h²) off (about 1e-3 here) and fail this.
  const double a = 0.3, b = 0.2;
  MeshSize size;
  size.triangles = 800;
  const TriMesh mesh = make_plate(a, b, size);
  const RigidBodyInertia I = shell_inertia(mesh, kSteelAreaDensity);
  const double m = kSteelAreaDensity * a * b;
  EXPECT_NEAR(I.mass / m, 1.0, 1e-12);
  EXPECT_LE(I.center_of_mass.norm(), 1e-12);
  const Eigen::Vector3d exact(m * b * b / 12, m * a * a / 12, m * (a * a + b * b) / 12);
  std::printf("plate: Ixx Iyy Izz relative errors %.2e %.2e %.2e, off-diagonal %.2e\n",
              I.inertia(0, 0) / exact(0) - 1, I.inertia(1, 1) / exact(1) - 1, I.inertia(2, 2) / exact(2) - 1,
              (I.inertia - Eigen::Matrix3d(I.inertia.diagonal().asDiagonal())).norm() / exact(2));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(I.inertia(k, k) / exact(k), 1.0, 1e-10) << "axis " << k;
  EXPECT_LE((I.inertia - Eigen::Matrix3d(I.inertia.diagonal().asDiagonal())).norm(), 1e-10 * exact(2));
}

TEST(ShellInertia, OpenCanIsWallPlusBottom) {
  // Open cylinder wall (radius r, height H) and bottom disc at z = 0:
  //   m_w = σ 2π r H, m_b = σ π r², z_c = m_w H/2 / m,
  //   I_zz = m_w r² + m_b r²/2,
  //   I_xx = m_w (r²/2 + H²/3) + m_b r²/4 − m z_c²   (about the COM).
  // The mesh's polygonal section has less area and inertia by O(h²/r²).
  const double r = 0.05, H = 0.12;
  const TriMesh mesh = coarse("can");
  const RigidBodyInertia I = shell_inertia(mesh, kSteelAreaDensity);
  const double mw = kSteelAreaDensity * 2 * kPi * r * H, mb = kSteelAreaDensity * kPi * r * r, m = mw + mb;
  const double zc = mw * H / 2 / m;
  const double Izz = mw * r * r + mb * r * r / 2;
  const double Ixx = mw * (r * r / 2 + H * H / 3) + mb * r * r / 4 - m * zc * zc;
  std::printf("can (%d triangles): m %.5f/%.5f kg, z_c %.5f/%.5f m, Ixx %.4e/%.4e, Izz %.4e/%.4e\n",
              mesh.num_triangles(), I.mass, m, I.center_of_mass.z(), zc, I.inertia(0, 0), Ixx, I.inertia(2, 2), Izz);
  EXPECT_NEAR(I.mass / m, 1.0, 0.01);
  EXPECT_NEAR(I.center_of_mass.z() / zc, 1.0, 0.01);
  EXPECT_LE(std::hypot(I.center_of_mass.x(), I.center_of_mass.y()), 1e-3 * r);
  EXPECT_NEAR(I.inertia(0, 0) / Ixx, 1.0, 0.01);
  EXPECT_NEAR(I.inertia(1, 1) / Ixx, 1.0, 0.01);
  EXPECT_NEAR(I.inertia(2, 2) / Izz, 1.0, 0.01);
}

// ---------------------------------------------------------------------------------------------
// (2) Momentum balance of a drop
// ---------------------------------------------------------------------------------------------

DropSpec spinning_drop() {
  DropSpec spec;
  spec.height = 0.2;
  spec.orientation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  spec.velocity = Eigen::Vector3d(0.3, -0.1, 0);
  spec.angular_velocity = Eigen::Vector3d(4, -3, 6);
  return spec;
}

double lowest_point(const TriMesh& mesh, const BodyPose& pose) {
  return ((mesh.vertices * pose.rotation.transpose()).rowwise() + pose.translation.transpose()).col(2).minCoeff();
}

class DropMomentum : public ::testing::TestWithParam<const char*> {};

TEST_P(DropMomentum, ContactImpulsesAndGravityBalanceTheMomentumChange) {
  const TriMesh mesh = coarse(GetParam());
  const RigidBodyInertia inertia = shell_inertia(mesh, kSteelAreaDensity);
  const DropSpec spec = spinning_drop();
  const double duration = 1.5;
  const DropResult r = simulate_drop(mesh, inertia, spec, duration, 1.0 / 240);

  // Linear: J_contact + J_gravity = m Δv, each component within 1 % of |m Δv|.
  const Eigen::Vector3d linear_error = r.contact_impulse + r.gravity_impulse - r.momentum_change;
  // Angular about the COM: Σ r × J = ΔL.
  const Eigen::Vector3d angular_error = r.contact_angular_impulse - r.angular_momentum_change;
  const Eigen::Vector3d L0 = spec.orientation * inertia.inertia * spec.orientation.transpose() * spec.angular_velocity;
  std::printf("%s: m = %.4f kg, %d steps, %d raw contacts -> %zu impacts (%d merged, %d resting)\n", GetParam(),
              inertia.mass, r.steps, r.raw_contacts, r.impacts.size(), r.merged, r.resting_dropped);
  std::printf("  |dP| = %.5e N s, max component error / |dP| = %.3e\n", r.momentum_change.norm(),
              linear_error.cwiseAbs().maxCoeff() / r.momentum_change.norm());
  std::printf("  |dL| = %.5e N m s (|L0| = %.2e), max component error / |dL| = %.3e\n",
              r.angular_momentum_change.norm(), L0.norm(),
              angular_error.cwiseAbs().maxCoeff() / r.angular_momentum_change.norm());
  for (size_t i = 0; i < std::min<size_t>(r.impacts.size(), 6); ++i)
    std::printf("  impact %zu: t = %.4f s, vertex %d, |J| = %.4e N s, approach %.3f m/s\n", i, r.impacts[i].time,
                r.impacts[i].vertex, r.impacts[i].impulse_world.norm(), r.impacts[i].approach_speed);

  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(linear_error(k)), 0.01 * r.momentum_change.norm()) << "component " << k;
    EXPECT_LE(std::abs(angular_error(k)), 0.01 * r.angular_momentum_change.norm()) << "component " << k;
  }
  // It is in fact exact to rounding (the recorded impulses are the solver's own, and L is kept
  // in flight); Bullet's default gyroscopic step alone would leave 0.6 %, the solver's contact
  // point on the other body's side 0.2 %.
  EXPECT_LE(linear_error.norm(), 1e-9 * r.momentum_change.norm());
  EXPECT_LE(angular_error.norm(), 1e-9 * r.angular_momentum_change.norm());
  // The drop happened: it fell about sqrt(2 h / g) before the first strike, bounced, and came to
  // rest on the ground (neither sunk into it nor still falling).
  ASSERT_GE(r.impacts.size(), 2u);
  EXPECT_GT(r.impacts.front().time, 0.1);
  EXPECT_LT(r.impacts.front().time, std::sqrt(2 * spec.height / spec.gravity) + 0.01);
  EXPECT_GT(r.impacts.front().approach_speed, 1.0);
  EXPECT_GT(r.resting_dropped, 0);
  EXPECT_EQ(int(r.impacts.size()), r.raw_contacts - r.resting_dropped - r.merged);
  EXPECT_TRUE(std::is_sorted(r.impacts.begin(), r.impacts.end(),
                             [](const DropImpact& a, const DropImpact& b) { return a.time < b.time; }));
  ASSERT_EQ(r.poses.size(), size_t(std::floor(duration * 240 + 1e-9)) + 1);
  EXPECT_NEAR(lowest_point(mesh, r.poses.front()), spec.height, 1e-12);
  EXPECT_NEAR(lowest_point(mesh, r.poses.back()), 0.0, 2e-3);
  // Body frame and world frame of the same impulse agree through the pose at its time.
  const DropImpact& first = r.impacts.front();
  const BodyPose pose = pose_at(r, first.time);
  EXPECT_LE((pose.rotation * first.impulse_body - first.impulse_world).norm(), 0.05 * first.impulse_world.norm());
  EXPECT_LE((pose.rotation * mesh.vertices.row(first.vertex).transpose() + pose.translation - first.point_world).norm(),
            0.01);
}

INSTANTIATE_TEST_SUITE_P(Shapes, DropMomentum, ::testing::Values("bowl", "can"),
                         [](const auto& info) { return std::string(info.param); });

TEST(DropPhysics, SphereBouncesWithItsRestitution) {
  // Dropped without spin from h: it strikes at v = sqrt(2 g h) after sqrt(2 h / g), receives
  // J = m (1 + e) v, flies 2 e v / g and strikes again at e v. Baumgarte position correction in
  // the velocities (Bullet's default for shallow contact) made the second strike 0.63 v for
  // e = 0.5, the flight 25 % long.
  const TriMesh mesh = make_icosphere(0.05, 3);
  const RigidBodyInertia inertia = shell_inertia(mesh, kSteelAreaDensity);
  DropSpec spec;
  spec.height = 0.2;
  spec.restitution = 0.5;
  const DropResult r = simulate_drop(mesh, inertia, spec, 1.0, 0.01);
  ASSERT_GE(r.impacts.size(), 3u);
  const double v = std::sqrt(2 * spec.gravity * spec.height), e = spec.restitution;
  const DropImpact &first = r.impacts[0], &second = r.impacts[1];
  std::printf("sphere: strikes at %.4f s (%.4f), %.4f s (%.4f); approach %.4f m/s (%.4f), then %.4f v (e = %.2f); "
              "J_z = %.4f N s (%.4f)\n",
              first.time, std::sqrt(2 * spec.height / spec.gravity), second.time,
              first.time + 2 * e * v / spec.gravity, first.approach_speed, v, second.approach_speed / first.approach_speed,
              e, first.impulse_world.z(), inertia.mass * (1 + e) * v);
  EXPECT_NEAR(first.time, std::sqrt(2 * spec.height / spec.gravity), 2 * spec.time_step);
  EXPECT_NEAR(first.approach_speed / v, 1.0, 0.01);
  EXPECT_NEAR(first.impulse_world.z() / (inertia.mass * (1 + e) * v), 1.0, 0.02);
  EXPECT_NEAR(second.approach_speed / first.approach_speed, e, 0.02);
  EXPECT_NEAR((second.time - first.time) / (2 * e * v / spec.gravity), 1.0, 0.02);
  // A straight drop gets an upward blow; friction has next to nothing to do.
  EXPECT_LE(std::hypot(first.impulse_world.x(), first.impulse_world.y()), 0.05 * first.impulse_world.z());
}

// ---------------------------------------------------------------------------------------------
// (3) Determinism
// ---------------------------------------------------------------------------------------------

bool bit_identical(const DropImpact& a, const DropImpact& b) {
  auto same = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof(x)) == 0; };
  return same(a.time, b.time) && a.vertex == b.vertex && same(a.impulse_body, b.impulse_body) &&
         same(a.impulse_world, b.impulse_world) && same(a.point_world, b.point_world) &&
         same(a.approach_speed, b.approach_speed);
}

TEST(DropDeterminism, SameSeedGivesBitIdenticalImpacts) {
  const TriMesh mesh = coarse("bowl");
  const RigidBodyInertia inertia = shell_inertia(mesh, kSteelAreaDensity);
  DropSpec spec = spinning_drop();
  spec.seed = 7;
  const DropResult a = simulate_drop(mesh, inertia, spec, 1.0, 0.01);
  const DropResult b = simulate_drop(mesh, inertia, spec, 1.0, 0.01);
  ASSERT_FALSE(a.impacts.empty());
  ASSERT_EQ(a.impacts.size(), b.impacts.size());
  for (size_t i = 0; i < a.impacts.size(); ++i) EXPECT_TRUE(bit_identical(a.impacts[i], b.impacts[i])) << "impact " << i;
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (size_t i = 0; i < a.poses.size(); ++i)
    EXPECT_TRUE(a.poses[i].rotation == b.poses[i].rotation && a.poses[i].translation == b.poses[i].translation)
        << "pose " << i;
  // Another seed orders the constraints differently; print whether that changed the run.
  spec.seed = 8;
  const DropResult c = simulate_drop(mesh, inertia, spec, 1.0, 0.01);
  bool differs = c.impacts.size() != a.impacts.size();
  for (size_t i = 0; !differs && i < a.impacts.size(); ++i) differs = !bit_identical(a.impacts[i], c.impacts[i]);
  std::printf("seed 7: %zu impacts; seed 8: %zu impacts, %s\n", a.impacts.size(), c.impacts.size(),
              differs ? "different" : "identical");
  EXPECT_TRUE(differs) << "the seed does not reach the solver's random order";
}

// ---------------------------------------------------------------------------------------------
// (4) Which modes a drop excites depends on how the object lands
// ---------------------------------------------------------------------------------------------

// The modal impulses J_i = φ_i(vertex)·J_body of one impact (mass-normalized modes: the modal
// velocity jumps by J_i), or per mode the RMS over all impacts: they are milliseconds apart, many
// periods of these modes, so their energies add, E_i ∝ Σ_k J_ik².
Eigen::VectorXd modal_impulses(const ModalModel& model, const DropImpact& j) {
  Eigen::VectorXd J(model.num_modes());
  for (int i = 0; i < model.num_modes(); ++i) J(i) = model.shapes[size_t(i)].row(j.vertex).dot(j.impulse_body.transpose());
  return J;
}
Eigen::VectorXd rms_modal_impulses(const ModalModel& model, const DropResult& drop) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(model.num_modes());
  for (const DropImpact& j : drop.impacts) e += modal_impulses(model, j).cwiseAbs2();
  return e.cwiseSqrt();
}

// The axisymmetric can's modes come in near-degenerate pairs (cos nθ, sin nθ) whose split of a
// strike depends only on its azimuth relative to the mesh: compare multiplets, |J_g| = sqrt(Σ_{i∈g} J_i²),
// a multiplet being consecutive modes within 1 % in frequency.
std::vector<int> multiplets(const ModalModel& model) {
  std::vector<int> group(size_t(model.num_modes()));
  int g = 0;
  for (int i = 1; i < model.num_modes(); ++i) {
    if (model.frequency_hz(i) > 1.01 * model.frequency_hz(i - 1)) ++g;
    group[size_t(i)] = g;
  }
  return group;
}
Eigen::VectorXd by_multiplet(const Eigen::VectorXd& J, const std::vector<int>& group) {
  Eigen::VectorXd G = Eigen::VectorXd::Zero(group.back() + 1);
  for (int i = 0; i < J.size(); ++i) G(group[size_t(i)]) += J(i) * J(i);
  return G.cwiseSqrt();
}

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return std::abs(a.dot(b)) / (a.norm() * b.norm()); }

std::vector<int> top(const Eigen::VectorXd& e, int count) {
  std::vector<int> order(size_t(e.size()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return e(a) > e(b); });
  order.resize(size_t(std::min<Eigen::Index>(count, e.size())));
  return order;
}
std::string list(const std::vector<int>& t) {
  std::string s;
  for (int i : t) s += " " + std::to_string(i);
  return s;
}
size_t in_common(std::vector<int> a, std::vector<int> b) {
  std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
  std::vector<int> c;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(c));
  return c.size();
}

TEST(DropModes, TurnedNinetyDegreesExcitesOtherModes) {
  // The can, upright, lands on its bottom rim (an almost axial blow at the bottom's edge); turned
  // 90° about x it lands on its wall (a radial blow). The first strike is the loud one, and the
  // one compared: later on the upright can tips over and also ends up rocking on its wall.
  const TriMesh mesh = coarse("can");
  Material steel = load_material("steel");
  steel.thickness = 0.5e-3;
  ShellModesOptions options;
  options.solve.num_modes = 20;
  options.solve.progress = false;
  const ModalModel model = compute_shell_modes(mesh, steel, false, options);
  ASSERT_EQ(model.num_modes(), 20);
  const RigidBodyInertia inertia = shell_inertia(mesh, steel.density * steel.thickness);

  DropSpec upright;
  upright.height = 0.2;
  upright.angular_velocity = Eigen::Vector3d(0.5, 0.3, 0);
  DropSpec on_side = upright;
  on_side.orientation = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const DropResult a = simulate_drop(mesh, inertia, upright, 1.0, 0.01);
  const DropResult b = simulate_drop(mesh, inertia, on_side, 1.0, 0.01);
  ASSERT_FALSE(a.impacts.empty());
  ASSERT_FALSE(b.impacts.empty());

  const std::vector<int> group = multiplets(model);
  const Eigen::VectorXd ja = modal_impulses(model, a.impacts.front()), jb = modal_impulses(model, b.impacts.front());
  const Eigen::VectorXd ra = rms_modal_impulses(model, a), rb = rms_modal_impulses(model, b);
  std::printf("first strikes: upright t = %.4f s vertex %d |J| = %.3f N s; on side t = %.4f s vertex %d |J| = %.3f N s\n",
              a.impacts.front().time, a.impacts.front().vertex, a.impacts.front().impulse_world.norm(),
              b.impacts.front().time, b.impacts.front().vertex, b.impacts.front().impulse_world.norm());
  std::printf("mode multiplet  f (Hz)   first strike |J_i|       RMS over all impacts  (sqrt(kg) m/s)\n");
  std::printf("                          upright   on side      upright   on side\n");
  for (int i = 0; i < model.num_modes(); ++i)
    std::printf("%4d %6d %10.1f   %9.4f %9.4f    %9.4f %9.4f\n", i, group[size_t(i)], model.frequency_hz(i),
                std::abs(ja(i)), std::abs(jb(i)), ra(i), rb(i));
  const Eigen::VectorXd ga = by_multiplet(ja, group), gb = by_multiplet(jb, group);
  const double c_first = correlation(ga, gb), c_first_modes = correlation(ja.cwiseAbs(), jb.cwiseAbs());
  const double c_all = correlation(by_multiplet(ra, group), by_multiplet(rb, group));
  const std::vector<int> ta = top(ga, 3), tb = top(gb, 3);
  std::printf("first strike: top 3 multiplets upright:%s, on side:%s (%zu in common); top 5 modes:%s /%s\n",
              list(ta).c_str(), list(tb).c_str(), in_common(ta, tb), list(top(ja.cwiseAbs(), 5)).c_str(),
              list(top(jb.cwiseAbs(), 5)).c_str());
  std::printf("correlation of |J|: by multiplet %.3f, by mode %.3f; all impacts (RMS, by multiplet) %.3f\n", c_first,
              c_first_modes, c_all);
  EXPECT_LT(c_first, 0.9);
  EXPECT_NE(ta.front(), tb.front()) << "the same multiplet takes the largest share of both strikes";
  EXPECT_LE(in_common(ta, tb), 1u);
}

// ---------------------------------------------------------------------------------------------
// (5) Bad input
// ---------------------------------------------------------------------------------------------

TEST(DropInput, BadInputIsRefusedWithAFix) {
  const TriMesh mesh = make_icosphere(0.05, 1);
  const RigidBodyInertia inertia = shell_inertia(mesh, kSteelAreaDensity);
  const DropSpec spec;
  auto refused = [](auto&& call) {
    try {
      call();
    } catch (const InputError& e) {
      return !e.fix().empty();
    }
    return false;
  };
  // A valid call, and its poses: pose_at interpolates between them and clamps outside.
  const DropResult ok = simulate_drop(mesh, inertia, spec, 0.05, 0.01);
  ASSERT_EQ(ok.poses.size(), 6u);
  EXPECT_EQ(pose_at(ok, -1.0).translation, ok.poses.front().translation);
  EXPECT_EQ(pose_at(ok, 1.0).translation, ok.poses.back().translation);
  const BodyPose mid = pose_at(ok, 0.025);
  EXPECT_NEAR(mid.translation.z(), 0.5 * (ok.poses[2].translation.z() + ok.poses[3].translation.z()), 1e-12);
  RigidBodyInertia massless = inertia;
  massless.mass = 0;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, massless, spec, 0.05, 0.01); }));
  massless.mass = -1;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, massless, spec, 0.05, 0.01); }));
  RigidBodyInertia flat = inertia;
  flat.inertia(2, 2) = 0, flat.inertia(0, 0) = 0, flat.inertia(1, 1) = 0;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, flat, spec, 0.05, 0.01); }));
  DropSpec below = spec;
  below.height = -0.01;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, below, 0.05, 0.01); }));
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, spec, 0, 0.01); }));
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, spec, -1, 0.01); }));
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, spec, 0.05, 0); }));
  EXPECT_TRUE(refused([&] { simulate_drop(TriMesh{}, inertia, spec, 0.05, 0.01); }));
  EXPECT_TRUE(refused([&] { shell_inertia(TriMesh{}, kSteelAreaDensity); }));
  EXPECT_TRUE(refused([&] { shell_inertia(mesh, 0); }));
  DropSpec nan_spin = spec;
  nan_spin.angular_velocity.y() = std::nan("");
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, nan_spin, 0.05, 0.01); }));
  DropSpec inf_height = spec;
  inf_height.height = INFINITY;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, inf_height, 0.05, 0.01); }));
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, spec, NAN, 0.01); }));
  TriMesh nan_mesh = mesh;
  nan_mesh.vertices(3, 1) = std::nan("");
  EXPECT_TRUE(refused([&] { simulate_drop(nan_mesh, inertia, spec, 0.05, 0.01); }));
  RigidBodyInertia nan_com = inertia;
  nan_com.center_of_mass.x() = NAN;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, nan_com, spec, 0.05, 0.01); }));
  DropSpec sheared = spec;
  sheared.orientation(0, 1) = 0.5;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, sheared, 0.05, 0.01); }));
  DropSpec mirrored = spec;
  mirrored.orientation = Eigen::Vector3d(1, 1, -1).asDiagonal();
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, mirrored, 0.05, 0.01); }));
  RigidBodyInertia skew = inertia;
  skew.inertia(0, 1) += 1e-3 * inertia.inertia(0, 0);
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, skew, spec, 0.05, 0.01); }));
  EXPECT_TRUE(refused([&] { pose_at(DropResult{}, 0.0); }));
  DropSpec no_step = spec;
  no_step.time_step = 0;
  EXPECT_TRUE(refused([&] { simulate_drop(mesh, inertia, no_step, 0.05, 0.01); }));
}

}  // namespace
}  // namespace shellsound
