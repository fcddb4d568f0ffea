#pragma once
// An object's impacts as synthesis uses them (vertex, impulse vector in the body frame, contact
// model; docs/theory.md §13.1), and the planner's physical estimates made from them: the impulse
// of a scene impact before the modes exist, and the peak deflection it causes (docs/theory.md §13.3).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "meshes/tri_mesh.h"
#include "modal/material.h"
#include "modal/modal_model.h"
#include "synthesis/contact.h"
#include "synthesis/drop_simulation.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/scene.h"

namespace shellsound {

// One impact on an object, resolved.
struct ObjectStrike {
  double time = 0;
  int vertex = 0;
  Eigen::Vector3d J = Eigen::Vector3d::Zero();  // impulse on the object, body frame (N·s)
  ContactModel contact;
  std::string source;                           // "impact j" (the scene's impacts[j]) or "drop"
};

// The strikes on object `object`: its scene impacts in their order, then (when it is dropped) its
// drop's impacts, all sorted by time. `model` holds the modes (its mesh is the one struck);
// `surface` is the object's checked surface (a solid's impact vertex indexes it); `shell` and
// `from_artifacts` as the object is (v1 objects keep ideal impulses unless given a speed).
std::vector<ObjectStrike> resolve_strikes(const std::vector<SceneImpact>& impacts, const std::string& object,
                                          const ModalModel& model, const TriMesh& surface, bool shell,
                                          bool from_artifacts, const DropResult* drop);

// Each strike in modal coordinates: J_i = φ_i(v)·J S(ω_i), at the contact force's centroid time.
std::vector<ModalImpulse> modal_impulses(const std::vector<ObjectStrike>& strikes, const ModalModel& model);

// J of a scene impact before the modes are known (speed-based impacts through the contact) on a
// surface of material `surface` (a shell's thickness its plate impedance's).
double estimated_impulse(const SceneImpact& impact, const Material& surface, bool shell);

// The infinite plate's drive-point deflection under an impulse J: w = J / (8 √(D ρh)),
// D = E h³ / (12 (1 − ν²)) (docs/theory.md §13.3).
double infinite_plate_deflection(const Material& plate, double impulse);

// Peak |u| over the struck vertices, each strike alone, of the linear modal response (m).
double linear_peak_deflection(const ModalModel& model, const std::vector<ObjectStrike>& strikes);

}  // namespace shellsound
