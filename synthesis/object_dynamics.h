#pragma once
// One object's sound model at one listener: its modal oscillators (material + radiation damping),
// the complex transfer of each mode to the listener, the impulses in modal coordinates, and for
// nonlinear synthesis the reduced remainder. Built from artifacts already checked against each
// other; rendering it is then a pure function of these numbers.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "acoustics/ffat_map.h"
#include "modal/modal_model.h"
#include "synthesis/listener_transfer.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/nonlinear/nonlinear_synthesis.h"
#include "synthesis/nonlinear/reduced_forces.h"
#include "synthesis/scene.h"

namespace shellsound {

struct ObjectDynamicsOptions {
  TransferModel transfer = TransferModel::ffat;
  ListenerSum sum = ListenerSum::phase_correct;
  bool radiation_damping = true;  // add the maps' d_rad,i
  const CubatureRule* cubature = nullptr;  // nonlinear synthesis with this rule (already checked against the model)
  // float32 rows by default: 3× faster at r = 200, C = 800, force within 1e-5 of float64
  // (synthesis/nonlinear/reduced_forces.h, tests ReducedForces.Float32RowsStayCloseAndConsistent and
  // NonlinearShell.EnergyOverOneHundredThousandStepsExactAndCubature).
  CubatureStorage cubature_storage = CubatureStorage::float32;
  AirProperties air;
  NonlinearSynthesisOptions nonlinear_options;
};

struct ObjectDynamics {
  ModalOscillators oscillators;          // one per reduced coordinate
  Eigen::VectorXcd transfer;             // c_i at the listener (0 for coordinates without a map)
  std::vector<ModalImpulse> impulses;
  bool nonlinear = false;
  RemainderFunction remainder;           // nonlinear only
  std::shared_ptr<const void> remainder_owner;
  NonlinearSynthesisOptions nonlinear_options;
};

// d_i = mass_damping + stiffness_damping λ_i (+ d_rad,i from the maps).
Eigen::VectorXd modal_damping(const ModalModel& model, const acoustics::FfatMaps* maps, bool radiation_damping);

// The modal impulse of J (N·s) at `vertex`: J_i = φ_i(vertex)·J (mass-normalized modes, so the
// modal velocity jumps by J_i).
ModalImpulse modal_impulse(const ModalModel& model, int vertex, const Eigen::Vector3d& J, double time);

// Keeps the first r modes.
void truncate_modes(ModalModel& model, int r);

ObjectDynamics build_object_dynamics(const ModalModel& model, const acoustics::FfatMaps* maps,
                                     const Eigen::Vector3d& listener, double sample_rate,
                                     const std::vector<SceneImpact>& impacts, const ObjectDynamicsOptions& options);

// Builds the reduced basis the rule was trained on (its first num_modes modes; the model must hold
// exactly those) and sets d's remainder to the rule's cubature, its rows stored as `storage`.
void attach_nonlinear_remainder(const ModalModel& model, const CubatureRule& rule, ObjectDynamics& d,
                                CubatureStorage storage = CubatureStorage::float32);

struct RenderStats {
  int modes = 0, modes_silent = 0, substeps = 1;  // modes: the modal model's; silent: of those, cannot ring
  int derivative_coordinates = 0;                  // quasi-static augmentation coordinates (nonlinear)
  double extra_sweeps_per_step = 0;                // their sweeps beyond the first, per time step
  double input_energy = 0, max_energy = 0;
};
std::vector<double> render_object(const ObjectDynamics& dynamics, int num_samples, RenderStats* stats = nullptr);

}  // namespace shellsound
