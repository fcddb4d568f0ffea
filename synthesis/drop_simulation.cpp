#include "synthesis/drop_simulation.h"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/Gimpact/btGImpactCollisionAlgorithm.h>
#include <BulletCollision/Gimpact/btGImpactShape.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "common/error.h"

namespace shellsound {
namespace {

// GImpact's collision margin. Against the plane it only widens the bounding box test (the plane
// is moved down by the same amount so that contact starts when a vertex reaches z = 0), so it can
// be much smaller than Bullet's 4 cm default, which would be a third of a 0.1 m object.
constexpr double kCollisionMargin = 5e-4;
// Sequential-impulse sweeps per step: the impacts' multiple contact points converge well within.
constexpr int kSolverIterations = 20;
// More steps than this is a mistaken duration or time step, not a drop.
constexpr long long kMaxSteps = 20'000'000;

void require_finite(double x, const std::string& what) {
  if (!std::isfinite(x)) throw InputError("drop: " + what + " is not finite", "give a finite number");
}
template <typename Derived>
void require_finite(const Eigen::MatrixBase<Derived>& x, const std::string& what) {
  if (!x.allFinite()) throw InputError("drop: " + what + " has a non-finite entry", "give finite numbers");
}

void check_mesh(const TriMesh& mesh) {
  if (mesh.num_vertices() == 0 || mesh.num_triangles() == 0)
    throw InputError("drop: the mesh is empty (" + std::to_string(mesh.num_vertices()) + " vertices, " +
                         std::to_string(mesh.num_triangles()) + " triangles)",
                     "give the object's surface mesh");
  require_finite(mesh.vertices, "mesh vertices");
  if (mesh.triangles.minCoeff() < 0 || mesh.triangles.maxCoeff() >= mesh.num_vertices())
    throw InputError("drop: a triangle refers to a vertex outside 0.." + std::to_string(mesh.num_vertices() - 1),
                     "fix the mesh's triangle indices (0-based)");
}

Eigen::Vector3d to_eigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btVector3 to_bullet(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Matrix3d to_eigen(const btMatrix3x3& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}
btMatrix3x3 to_bullet(const Eigen::Matrix3d& r) {
  return btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
}

// One manifold point's impulse on the object during one step, before merging and dropping.
struct RawContact {
  double time;                // start of the step
  Eigen::Vector3d impulse;    // world, on the object
  Eigen::Vector3d point;      // world, the object's side of the contact as the solver used it
  Eigen::Vector3d point_body; // the same point in the body frame at the start of the step
  Eigen::Matrix3d rotation;   // body -> world at the start of the step
  double approach_speed;
};

// The principal frame of the body: x_body = center_of_mass + axes x_principal, det axes = +1.
struct PrincipalFrame {
  Eigen::Matrix3d axes;
  Eigen::Vector3d moments;  // I_p, diagonal of the inertia in that frame
};

PrincipalFrame principal_frame(const RigidBodyInertia& inertia) {
  const Eigen::Matrix3d I = 0.5 * (inertia.inertia + inertia.inertia.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  PrincipalFrame f{eig.eigenvectors(), eig.eigenvalues()};
  if (f.axes.determinant() < 0) f.axes.col(2) *= -1;
  return f;
}

}  // namespace

RigidBodyInertia shell_inertia(const TriMesh& mesh, double area_density) {
  check_mesh(mesh);
  if (!std::isfinite(area_density) || !(area_density > 0))
    throw InputError("shell_inertia: area density " + std::to_string(area_density) + " kg/m^2 is not positive",
                     "give rho * h (density times thickness), e.g. 7850 * 0.5e-3 for 0.5 mm steel");
  // Exact moments of a uniform triangle (the integrand is quadratic, the midpoint-of-edges rule
  // is exact for it): ∫ x dA = A s/3, ∫ x xᵀ dA = A (Σ v vᵀ + s sᵀ)/12.
  double mass = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(t, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(t, 2)).transpose();
    const double m = area_density * 0.5 * (b - a).cross(c - a).norm();
    const Eigen::Vector3d s = a + b + c;
    mass += m;
    first += m * s / 3;
    second += m / 12 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(mass > 0))
    throw InputError("shell_inertia: the mesh has zero area", "give a mesh with non-degenerate triangles");
  RigidBodyInertia r;
  r.mass = mass;
  r.center_of_mass = first / mass;
  // Parallel axis: C about the COM = ∫ x xᵀ dm − m c cᵀ; I = tr(C) 1 − C.
  const Eigen::Matrix3d C = second - mass * r.center_of_mass * r.center_of_mass.transpose();
  r.inertia = C.trace() * Eigen::Matrix3d::Identity() - C;
  r.inertia = 0.5 * (r.inertia + r.inertia.transpose()).eval();
  return r;
}

DropResult simulate_drop(const TriMesh& mesh, const RigidBodyInertia& inertia, const DropSpec& spec, double duration,
                         double pose_interval) {
  // --- Input ------------------------------------------------------------------------------
  check_mesh(mesh);
  require_finite(inertia.mass, "mass");
  require_finite(inertia.center_of_mass, "center of mass");
  require_finite(inertia.inertia, "inertia tensor");
  if (!(inertia.mass > 0))
    throw InputError("drop: mass " + std::to_string(inertia.mass) + " kg is not positive",
                     "give the object's mass (shell_inertia(mesh, rho * h))");
  require_finite(spec.height, "height");
  require_finite(spec.orientation, "orientation");
  require_finite(spec.velocity, "velocity");
  require_finite(spec.angular_velocity, "angular velocity");
  require_finite(spec.release_time, "release time");
  require_finite(spec.restitution, "restitution");
  require_finite(spec.friction, "friction");
  require_finite(spec.gravity, "gravity");
  require_finite(spec.time_step, "time step");
  require_finite(spec.merge_window, "merge window");
  require_finite(spec.resting_speed, "resting speed");
  require_finite(duration, "duration");
  require_finite(pose_interval, "pose interval");
  if (spec.height < 0)
    throw InputError("drop: height " + std::to_string(spec.height) + " m is below the ground",
                     "give the release height of the object's lowest point, >= 0");
  if (!(duration > 0))
    throw InputError("drop: duration " + std::to_string(duration) + " s is not positive", "give how long to simulate");
  if (!(pose_interval > 0))
    throw InputError("drop: pose interval " + std::to_string(pose_interval) + " s is not positive",
                     "give the spacing of the recorded poses, e.g. 1/240 s");
  if (!(spec.time_step > 0) || spec.time_step > 0.01)
    throw InputError("drop: time step " + std::to_string(spec.time_step) + " s is not in (0, 0.01]",
                     "use a fixed step of about 1/2000 s for objects of 0.1 m");
  if (duration / spec.time_step > double(kMaxSteps))
    throw InputError("drop: " + std::to_string(duration / spec.time_step) + " steps are too many",
                     "shorten the duration or lengthen the time step");
  if (duration / pose_interval > double(kMaxSteps))
    throw InputError("drop: " + std::to_string(duration / pose_interval) + " poses are too many",
                     "lengthen the pose interval (the animation's frame time, e.g. 1/240 s)");
  if (spec.restitution < 0 || spec.restitution > 1)
    throw InputError("drop: restitution " + std::to_string(spec.restitution) + " is not in [0, 1]",
                     "give the object-ground coefficient of restitution");
  if (spec.friction < 0)
    throw InputError("drop: friction " + std::to_string(spec.friction) + " is negative", "give a coefficient >= 0");
  if (spec.gravity < 0)
    throw InputError("drop: gravity " + std::to_string(spec.gravity) + " m/s^2 is negative",
                     "give the magnitude of g (it acts along -z)");
  if (spec.merge_window < 0 || spec.resting_speed < 0)
    throw InputError("drop: negative merge window or resting speed", "give both >= 0");
  if ((spec.orientation.transpose() * spec.orientation - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      spec.orientation.determinant() < 0)
    throw InputError("drop: the orientation is not a rotation (RᵀR != 1 or det R < 0)",
                     "give an orthonormal body-to-world rotation, e.g. from Eigen::AngleAxisd");
  // Within 1e-6 of a rotation: made one to rounding, as Bullet keeps whatever basis it is given.
  const Eigen::Matrix3d R0 = Eigen::Quaterniond(spec.orientation).normalized().toRotationMatrix();
  if ((inertia.inertia - inertia.inertia.transpose()).norm() > 1e-9 * inertia.inertia.norm())
    throw InputError("drop: the inertia tensor is not symmetric", "give the symmetric tensor about the centre of mass");
  const PrincipalFrame principal = principal_frame(inertia);
  if (!(principal.moments.minCoeff() > 1e-12 * principal.moments.maxCoeff()) || !(principal.moments.minCoeff() > 0))
    throw InputError("drop: the inertia tensor is not positive definite (principal moments " +
                         std::to_string(principal.moments(0)) + ", " + std::to_string(principal.moments(1)) + ", " +
                         std::to_string(principal.moments(2)) + " kg m^2)",
                     "give the inertia about the centre of mass of a body with extent in 3-D (shell_inertia)");

  const double m = inertia.mass, dt = spec.time_step;
  const Eigen::Vector3d& c = inertia.center_of_mass;
  const Eigen::Matrix3d& E = principal.axes;
  const Eigen::Vector3d& Ip = principal.moments;
  // World inertia of the principal-frame rotation Rp: I_w = Rp diag(I_p) Rpᵀ.
  auto world_inertia = [&](const Eigen::Matrix3d& Rp) -> Eigen::Matrix3d { return Rp * Ip.asDiagonal() * Rp.transpose(); };
  auto world_inertia_inverse = [&](const Eigen::Matrix3d& Rp) -> Eigen::Matrix3d {
    return Rp * Ip.cwiseInverse().asDiagonal() * Rp.transpose();
  };

  // --- Bullet world ------------------------------------------------------------------------
  // Destroyed in reverse order: the world first (it unregisters the bodies), the bodies, shapes,
  // and the machinery they use.
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher(&configuration);
  btGImpactCollisionAlgorithm::registerAlgorithm(&dispatcher);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  solver.setRandSeed(spec.seed);

  // The collision surface in the principal frame about the COM: x_p = Eᵀ (x_body − c). Bullet's
  // btRigidBody takes a diagonal inertia, so its local frame must be the principal one.
  std::vector<btScalar> principal_vertices(size_t(3 * mesh.num_vertices()));
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d xp = E.transpose() * (mesh.vertices.row(v).transpose() - c);
    for (int k = 0; k < 3; ++k) principal_vertices[size_t(3 * v + k)] = xp(k);
  }
  std::vector<int> indices(mesh.triangles.data(), mesh.triangles.data() + 3 * mesh.num_triangles());
  btTriangleIndexVertexArray mesh_interface(mesh.num_triangles(), indices.data(), 3 * sizeof(int),
                                            mesh.num_vertices(), principal_vertices.data(), 3 * sizeof(btScalar));
  btGImpactMeshShape object_shape(&mesh_interface);
  object_shape.setMargin(kCollisionMargin);
  object_shape.updateBound();
  // GImpact reports a vertex at distance z − plane − margin: the plane at −margin makes that the
  // vertex height z itself.
  btStaticPlaneShape ground_shape(btVector3(0, 0, 1), -kCollisionMargin);
  ground_shape.setMargin(0);

  // Release pose: body -> world R0, lowest posed vertex at `height`, COM above the origin.
  double lowest = std::numeric_limits<double>::infinity();
  for (int v = 0; v < mesh.num_vertices(); ++v)
    lowest = std::min(lowest, (R0 * (mesh.vertices.row(v).transpose() - c)).z());
  const Eigen::Vector3d com0(0, 0, spec.height - lowest);
  const Eigen::Matrix3d Rp0 = R0 * E;  // principal -> world

  btRigidBody::btRigidBodyConstructionInfo object_info(m, nullptr, &object_shape, to_bullet(Ip));
  object_info.m_startWorldTransform = btTransform(to_bullet(Rp0), to_bullet(com0));
  object_info.m_linearDamping = object_info.m_angularDamping = 0;
  object_info.m_friction = spec.friction;        // Bullet multiplies the pair's coefficients:
  object_info.m_restitution = spec.restitution;  // the ground's are 1.
  object_info.m_rollingFriction = object_info.m_spinningFriction = 0;  // pure torques: not in the manifolds
  btRigidBody object(object_info);
  btRigidBody::btRigidBodyConstructionInfo ground_info(0, nullptr, &ground_shape);
  ground_info.m_friction = ground_info.m_restitution = 1;
  btRigidBody ground(ground_info);

  object.setActivationState(DISABLE_DEACTIVATION);
  object.setSleepingThresholds(0, 0);
  // No gyroscopic term: Bullet's implicit one (BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY, the
  // default) solves I ω₂ + dt ω₂ × I ω₂ = I ω₁ in the body frame, the first-order truncation of
  // exp(dt ω₂×) I ω₂ = I ω₁, so L drifts by O((|ω| dt)²) per step: 0.6 % of the contacts'
  // angular impulse for the bowl of the tests (8 rad/s, 1.5 s). Without any term ω stays
  // constant in flight and L = I_w(R) ω turns with the body (10 % off). Instead L is kept
  // exactly, below.
  object.setFlags(0);
  object.setLinearVelocity(to_bullet(spec.velocity));
  object.setAngularVelocity(to_bullet(spec.angular_velocity));

  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &configuration);
  world.setGravity(btVector3(0, 0, -spec.gravity));
  btContactSolverInfo& info = world.getSolverInfo();
  info.m_numIterations = kSolverIterations;
  // Warm starting (a no-op here: GImpact rebuilds its manifolds every step), both friction
  // directions so that m_appliedImpulseLateral2 is filled, and the seeded random order.
  info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_RANDMIZE_ORDER;
  // Split impulse at every depth: penetration is corrected by pseudo-velocities that move the
  // body but never enter its momentum. Bullet splits only contacts deeper than the threshold
  // (penetration < −4 cm by default) and folds Baumgarte's erp·depth/dt into the velocity of all
  // shallower ones: at 1 mm depth and dt = 0.5 ms that is 0.4 m/s of extra rebound, and a sphere
  // with restitution 0.5 came back at 0.63 of its approach speed. The impulses stay in the
  // bookkeeping either way; the rebound is what is wrong.
  info.m_splitImpulse = 1;
  info.m_splitImpulsePenetrationThreshold = std::numeric_limits<double>::max();
  world.addRigidBody(&ground);
  world.addRigidBody(&object);

  // --- Time loop ---------------------------------------------------------------------------
  DropResult result;
  const long long steps = std::max<long long>(1, (long long)std::ceil(duration / dt - 1e-9));
  result.steps = int(steps);
  const double t0 = spec.release_time;
  const Eigen::Vector3d L0 = world_inertia(Rp0) * spec.angular_velocity;

  auto body_pose = [&](double t, const Eigen::Matrix3d& Rp, const Eigen::Vector3d& com) {
    // x_world = Rp x_p + com = Rp Eᵀ (x_body − c) + com.
    const Eigen::Matrix3d R = Rp * E.transpose();
    return BodyPose{t, R, com - R * c};
  };
  BodyPose previous = body_pose(t0, Rp0, com0);
  long long next_pose = 0;
  const long long num_poses = (long long)std::floor(duration / pose_interval + 1e-9) + 1;
  result.poses.reserve(size_t(num_poses));
  auto emit_poses_until = [&](const BodyPose& current, bool last) {
    while (next_pose < num_poses) {
      const double t = t0 + double(next_pose) * pose_interval;
      if (t > current.time && !last) break;
      BodyPose p{t, current.rotation, current.translation};
      if (t < current.time && current.time > previous.time) {
        const double s = (t - previous.time) / (current.time - previous.time);
        const Eigen::Quaterniond q0(previous.rotation), q1(current.rotation);
        p.rotation = q0.slerp(s, q1).toRotationMatrix();
        p.translation = (1 - s) * previous.translation + s * current.translation;
      }
      result.poses.push_back(p);
      ++next_pose;
    }
  };
  emit_poses_until(previous, false);

  std::vector<RawContact> raw;
  for (long long k = 0; k < steps; ++k) {
    const double t = t0 + double(k) * dt;
    const btTransform before = object.getWorldTransform();
    const Eigen::Matrix3d Rp = to_eigen(before.getBasis());
    const Eigen::Vector3d com = to_eigen(before.getOrigin());
    const Eigen::Vector3d v = to_eigen(object.getLinearVelocity()), w = to_eigen(object.getAngularVelocity());
    const Eigen::Matrix3d R = Rp * E.transpose();
    const Eigen::Vector3d translation = com - R * c;

    // One internal step of exactly dt (maxSubSteps = 0: no interpolation, no accumulator):
    // collision at the pose of time t, solve, integrate.
    world.stepSimulation(dt, 0, dt);

    // The step's contact impulses, as the solver applied them: on body A +n λ + d₁ λ₁ + d₂ λ₂
    // at getPositionWorldOnA() − origin_A; on body B the opposite at getPositionWorldOnB().
    for (int i = 0; i < dispatcher.getNumManifolds(); ++i) {
      const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(i);
      const bool is_a = manifold->getBody0() == &object;
      if (!is_a && manifold->getBody1() != &object) continue;
      const double sign = is_a ? 1 : -1;
      for (int j = 0; j < manifold->getNumContacts(); ++j) {
        const btManifoldPoint& pt = manifold->getContactPoint(j);
        const Eigen::Vector3d n = to_eigen(pt.m_normalWorldOnB);
        const Eigen::Vector3d J =
            sign * (n * pt.getAppliedImpulse() + to_eigen(pt.m_lateralFrictionDir1) * pt.m_appliedImpulseLateral1 +
                    to_eigen(pt.m_lateralFrictionDir2) * pt.m_appliedImpulseLateral2);
        if (J.squaredNorm() == 0) continue;  // a point inside the margin that did not push
        const Eigen::Vector3d p = to_eigen(is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        const Eigen::Vector3d r = p - com;
        result.contact_impulse += J;
        result.contact_angular_impulse += r.cross(J);
        // Normal approach speed of the object's point towards the ground, before the step:
        // −(v + ω × r)·n_object, n_object = sign n pointing from the ground to the object.
        const double approach = -(v + w.cross(r)).dot(sign * n);
        raw.push_back({t, J, p, R.transpose() * (p - translation), R, approach});
      }
    }

    // Free rotation keeps L = I_w ω. The solver changed ω with I_w of the pose at t, so
    // L = I_w(Rp) ω_solved is the angular momentum after the contacts; the step then rotated the
    // body, and its angular velocity at the new pose is I_w(Rp_new)⁻¹ L (torque-free Euler
    // equations, exact in L).
    const Eigen::Vector3d L = world_inertia(Rp) * to_eigen(object.getAngularVelocity());
    const Eigen::Matrix3d Rp_new = to_eigen(object.getWorldTransform().getBasis());
    object.setAngularVelocity(to_bullet(Eigen::Vector3d(world_inertia_inverse(Rp_new) * L)));

    const BodyPose current = body_pose(t + dt, Rp_new, to_eigen(object.getWorldTransform().getOrigin()));
    emit_poses_until(current, k + 1 == steps);
    previous = current;
  }

  const btTransform end = object.getWorldTransform();
  result.momentum_change = m * (to_eigen(object.getLinearVelocity()) - spec.velocity);
  result.angular_momentum_change = world_inertia(to_eigen(end.getBasis())) * to_eigen(object.getAngularVelocity()) - L0;
  result.gravity_impulse = Eigen::Vector3d(0, 0, -m * spec.gravity * dt * double(steps));
  result.raw_contacts = int(raw.size());

  world.removeRigidBody(&object);
  world.removeRigidBody(&ground);

  // --- Contacts -> impacts -----------------------------------------------------------------
  double largest = 0;  // |J| of the current impact's largest contact
  for (const RawContact& rc : raw) {
    if (rc.approach_speed < spec.resting_speed) {
      ++result.resting_dropped;
      continue;
    }
    const double size = rc.impulse.norm();
    const Eigen::Vector3d J_body = rc.rotation.transpose() * rc.impulse;
    if (!result.impacts.empty() && rc.time - result.impacts.back().time < spec.merge_window) {
      DropImpact& impact = result.impacts.back();
      impact.impulse_world += rc.impulse;
      impact.impulse_body += J_body;
      impact.approach_speed = std::max(impact.approach_speed, rc.approach_speed);
      if (size > largest) {
        largest = size;
        impact.vertex = nearest_vertex(mesh, rc.point_body);
        impact.point_world = rc.point;
      }
      ++result.merged;
      continue;
    }
    largest = size;
    result.impacts.push_back({rc.time, nearest_vertex(mesh, rc.point_body), J_body, rc.impulse, rc.point,
                              rc.approach_speed});
  }
  return result;
}

BodyPose pose_at(const DropResult& result, double time) {
  if (result.poses.empty())
    throw InputError("pose_at: the drop result holds no poses", "use the result of simulate_drop");
  require_finite(time, "pose time");
  const std::vector<BodyPose>& poses = result.poses;
  if (time <= poses.front().time) return poses.front();
  if (time >= poses.back().time) return poses.back();
  // The first pose later than `time`, and the one before it.
  const auto after = std::upper_bound(poses.begin(), poses.end(), time,
                                      [](double t, const BodyPose& p) { return t < p.time; });
  const BodyPose& a = *(after - 1);
  const BodyPose& b = *after;
  const double s = (time - a.time) / (b.time - a.time);
  const Eigen::Quaterniond qa(a.rotation), qb(b.rotation);
  return {time, qa.slerp(s, qb).toRotationMatrix(), (1 - s) * a.translation + s * b.translation};
}

}  // namespace shellsound
