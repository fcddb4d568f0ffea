#pragma once
// Backbone curve: the frequency of a shell's fundamental against its amplitude, from the reduced
// nonlinear model (synthesis/nonlinear/nonlinear_synthesis.h with the exact reduced remainder) and from the
// full-order reference (synthesis/nonlinear/full_order_shell.h, the same shell energy in the full space).
// Both start from rest with the fundamental's velocity alone, undamped; the frequency is the mean
// zero-crossing rate of the fundamental's coordinate (reduced: q_0; full: φ_0ᵀ M u) over the first
// few periods.
#include <vector>

#include "modal/modal_model.h"

namespace shellsound {

struct BackbonePoint {
  double deflection_over_h = 0;        // linear peak vertex deflection / thickness
  double reduced_hz = 0, full_hz = 0;  // measured frequencies
  double reduced_shift = 0, full_shift = 0;  // f / f_linear − 1
  double reduced_seconds = 0, full_seconds = 0;
};

struct BackboneOptions {
  std::vector<double> deflections_over_h{0.25, 0.5, 1.0};
  int periods = 4;
  int full_steps_per_period = 80;  // 0: the reduced model only
  int derivative_source_modes = 0;  // > 0: augment the basis with modal derivatives of these modes
  int substeps = 1;                 // reduced model: sub-steps per 44.1 kHz sample
  bool quasi_static_augmentation = true;  // derivative coordinates held quasi-statically
  int quasi_static_sweeps = 1;            // per step (NonlinearSynthesisOptions; 0: lagged one step)
};

// model: a shell model with the mid-edge energy (the basis is all its modes).
std::vector<BackbonePoint> backbone_study(const ModalModel& model, const BackboneOptions& options = {});

// `shellsound validate backbone`: a small steel can (about 360 triangles, 0.5 mm, 8 modes) and a
// free plate (about 300 triangles, 1 mm), the full-order reference against the reduced model on
// its modes and on modes + derivatives (solved at every step, and lagged one step); Markdown.
std::string run_backbone_report();

}  // namespace shellsound
