#pragma once
// A rigid object dropped on the ground plane z = 0, simulated with Bullet (double precision), and
// the contact impulses it receives turned into impacts in the body (mesh) frame, ready to become
// modal impulses J_i = φ_i(vertex)·impulse_body (synthesis/object_dynamics.h, modal_impulse).
//
// The object is a concave triangle surface (open can, bowl), collided as a btGImpactMeshShape in
// its principal frame about the centre of mass. Against the plane, GImpact tests every vertex, so
// every contact point is a mesh vertex: for a polyhedron on a plane the lowest point always is one.
//
// Contact impulses are read from Bullet's manifolds after every fixed step: the normal impulse
// along m_normalWorldOnB plus the two friction impulses along m_lateralFrictionDir1/2, with the
// sign of the side the object is on. They account for the object's momentum exactly (the
// result's balance fields): gravity m g dt per step is the only other force, position correction
// is split off the velocities (split impulse), and the rotation keeps angular momentum about the
// centre of mass L = R I_p Rᵀ ω through free flight (Bullet's first-order gyroscopic term is
// replaced by ω = I_world(R_new)⁻¹ L after each step; drop_simulation.cpp says why).
//
//   const TriMesh can = make_can(0.05, 0.12, size);
//   const RigidBodyInertia inertia = shell_inertia(can, 7850 * 0.5e-3);
//   DropSpec spec;  spec.height = 0.2;  spec.angular_velocity = {3, -2, 5};
//   const DropResult drop = simulate_drop(can, inertia, spec, 1.0, 1.0 / 240);
//   for (const DropImpact& j : drop.impacts) modal_impulse(model, j.vertex, j.impulse_body, j.time);
#include <Eigen/Core>
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound {

// Body frame (the mesh's coordinates); inertia about the centre of mass.
struct RigidBodyInertia {
  double mass = 0;                                           // kg
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  // m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();         // kg m^2
};

// A thin shell of area density σ = ρ h (kg/m^2) spread uniformly over the triangles: the exact
// mass, centre of mass and inertia of the piecewise flat surface (not lumped at the vertices).
// Per triangle of area A and vertices a, b, c (s = a + b + c):
//   m = σ A,   ∫ x dm = m s / 3,   ∫ x xᵀ dm = m (a aᵀ + b bᵀ + c cᵀ + s sᵀ) / 12,
// and I = tr(C) 1 − C with C = ∫ (x − c̄)(x − c̄)ᵀ dm about the centre of mass c̄.
RigidBodyInertia shell_inertia(const TriMesh& mesh, double area_density);

struct DropSpec {
  double height = 0.3;  // m: lowest point of the posed object above the ground plane z = 0 at release
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();  // body -> world rotation at release
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // world, m/s, of the COM at release
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // world, rad/s
  double release_time = 0;                   // s, scene time of release
  double restitution = 0.4, friction = 0.3;  // object-ground pair
  double gravity = 9.81;                     // m/s^2 along -z
  // Bullet solver's random constraint order (SOLVER_RANDMIZE_ORDER, setRandSeed): runs are
  // reproducible, bit for bit, for a seed.
  unsigned seed = 1;
  double time_step = 1.0 / 2000;  // s, the fixed physics step (one Bullet internal step each)
  double merge_window = 0.002;    // s: contacts closer in time than this to an impact's first contact merge into it
  // m/s: contacts whose normal approach speed is below this are resting contact and dropped. They
  // are the ground carrying the object's weight (and slow rolling): a steady force, not a strike.
  // Given to modal synthesis as one impulse per physics step they would ring every mode with a
  // spurious pulse train at the step rate, where the real static load only deflects the shell
  // quasi-statically, far below its first mode.
  double resting_speed = 0.05;
};

struct DropImpact {
  double time;                   // s, scene time: the start of the first step of the impact
  int vertex;                    // mesh vertex nearest (body frame) to the largest contact's point
  Eigen::Vector3d impulse_body;  // N s on the object, body frame: Σ R(t_k)ᵀ J_k over the merged contacts
  Eigen::Vector3d impulse_world; // N s on the object, world frame: Σ J_k
  Eigen::Vector3d point_world;   // m, the largest contact's point
  double approach_speed;         // m/s, the largest normal approach speed among the merged contacts
};

struct BodyPose {
  double time;               // s, scene time
  Eigen::Matrix3d rotation;  // x_world = rotation * x_body + translation
  Eigen::Vector3d translation;
};

struct DropResult {
  // Merged, resting contact dropped, sorted by time.
  std::vector<DropImpact> impacts;
  // At release + k pose_interval, k = 0, 1, ... while <= release + duration.
  std::vector<BodyPose> poses;
  // Momentum balance over the simulated span [release, release + steps dt] (steps = ⌈duration/dt⌉)
  // from ALL raw contact impulses, before merging and dropping:
  //   contact_impulse + gravity_impulse = momentum_change = m (v_end − v_release),
  //   contact_angular_impulse = angular_momentum_change (about the COM, world frame).
  Eigen::Vector3d contact_impulse = Eigen::Vector3d::Zero(), gravity_impulse = Eigen::Vector3d::Zero(),
                  momentum_change = Eigen::Vector3d::Zero();
  Eigen::Vector3d contact_angular_impulse = Eigen::Vector3d::Zero(), angular_momentum_change = Eigen::Vector3d::Zero();
  // raw_contacts: manifold points that carried an impulse (one per point per step);
  // resting_dropped: of those, below resting_speed; merged: of the rest, folded into an earlier
  // impact. impacts.size() = raw_contacts − resting_dropped − merged.
  int raw_contacts = 0, merged = 0, resting_dropped = 0;
  int steps = 0;  // physics steps taken
};

// Drops `mesh` (body frame) with the given inertia (shell_inertia, or any other with a positive
// definite tensor) as `spec` says and simulates `duration` seconds from release. Throws InputError
// for an empty or broken mesh, non-positive mass or inertia, height < 0, duration <= 0,
// pose_interval <= 0, a non-rotation orientation, or any non-finite number.
DropResult simulate_drop(const TriMesh& mesh, const RigidBodyInertia& inertia, const DropSpec& spec, double duration,
                         double pose_interval);

// The pose at `time`: rotation slerped and translation linear between the two neighbouring poses;
// the first or last pose outside their range.
BodyPose pose_at(const DropResult& result, double time);

}  // namespace shellsound
