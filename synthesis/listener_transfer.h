#pragma once
// The complex transfer c_i(x) of every mode to a listener at x: the pressure (Pa) at x per unit
// modal amplitude, in the maps' e^{-iωt} convention (docs/theory.md §0, the phase-correct sum).
#include <Eigen/Core>
#include <string>

#include "acoustics/ffat_map.h"
#include "modal/modal_model.h"

namespace shellsound {

enum class TransferModel {
  ffat,             // the FFAT maps of `shellsound transfer`: c_i = p_i(x)
  monopole,         // Harmonic Shells' comparison model: c_i = (k_i / r) e^{i k_i r}, one constant (1) for all modes
  volume_monopole,  // physical small-source limit: c_i = −ρ ω_i² V_i e^{i k_i r} / (4π r), V_i = ∮ φ_i·n dS
};
TransferModel parse_transfer_model(const std::string& s);  // "ffat" | "monopole" | "volume_monopole"
std::string to_string(TransferModel m);

// How the modes are summed: the phase-correct Σ Re{c_i q̂_i} of docs/theory.md §0, or Harmonic Shells'
// magnitude form Σ |c_i| q_i (which changes when an eigenvector's sign flips).
enum class ListenerSum { phase_correct, magnitude };
ListenerSum parse_listener_sum(const std::string& s);  // "phase" | "magnitude"

struct AirProperties {
  double sound_speed = 343.0, density = 1.225;
};

// c_i(x) for every mode of `model`; `maps` must be given for TransferModel::ffat (and must belong
// to the model: checked by the caller with acoustics::require_ffat_source). The monopoles are
// centred on the mesh's bounding-box centre. Under ListenerSum::magnitude, c_i becomes |c_i|.
Eigen::VectorXcd listener_transfer(const ModalModel& model, const acoustics::FfatMaps* maps, TransferModel transfer,
                                   ListenerSum sum, const Eigen::Vector3d& listener, const AirProperties& air);

// Warns (once per call) when `listener`, in the maps' frame, is inside the innermost sample
// radius of any mode's map, where its terms extrapolate. Callers check each listener once: a
// moving object's at its closest approach.
void warn_if_listener_inside_maps(const acoustics::FfatMaps& maps, const Eigen::Vector3d& listener);
// V_i = ∮ φ_i·n dS over the surface triangles (outward normals), the net volume change per unit
// modal amplitude (m³): zero for modes that only move air from side to side.
Eigen::VectorXd modal_volume_velocity(const ModalModel& model);

}  // namespace shellsound
