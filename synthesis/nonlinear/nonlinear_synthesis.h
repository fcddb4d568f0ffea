#pragma once
// Reduced nonlinear synthesis (docs/theory.md §6.6): in the reduced coordinates q (modes, unit mass)
//   q̈_i + d_i q̇_i + λ_i q_i = J_i δ(t − t0) − r_i(q),   r = ∇V the nonlinear remainder,
// each mode's linear part advanced exactly by the two-pole recursion of James & Pai (DyRT eq. 19),
//   q^k = 2ε cos θ q^{k-1} − ε² q^{k-2} + (2/(3ωω_d)) [ε cos(θ+γ) − ε² cos(2θ+γ)] Q^{k-1},
// ε = e^{−ξωτ}, θ = ω_d τ, γ = arcsin ξ, with the remainder Q^{k-1} = −r(q^{k-1}) added
// explicitly (a symmetric two-step, Gautschi-type scheme: exact when r = 0, for any step τ).
// The analytic signal of each coordinate comes from the recursion's states: for a free solution
// q^k = Re(C z^k), q̂^k = q^k + i (q^{k+1}/ε − ε q^{k-1}) / (2 sin θ) (symmetric in time).
//
// Energy guard: E = Σ_i ½ ω_i² |q̂_i|² + V(q) (the oscillators' energy from their analytic
// amplitude, exact for the linear part at any step, plus the remainder's potential) must stay
// within (1 + energy_tolerance) of the energy the impulses put in (measured as E's jump at each
// impulse). When it does not, the whole sound is recomputed with twice as many sub-steps per
// sample, up to max_substeps; past that the run stops with NumericalError (no WAV): never a
// limiter or clipping.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "synthesis/modal_synthesis.h"

namespace shellsound {

// V(q) and, when force != nullptr, ∇V(q) (the remainder r(q)).
using RemainderFunction = std::function<double(const Eigen::VectorXd& q, Eigen::VectorXd* force)>;

struct NonlinearSynthesisOptions {
  int substeps = 1;               // sub-steps per output sample to start with
  int max_substeps = 16;
  double energy_tolerance = 0.02;
  bool record_energy = false;     // keep E at every output sample
  // Coordinates held quasi-statically, λ_i q_i = −r_i(q) at every step, instead of integrated:
  // the stiff augmentation vectors (modal derivatives, 20–100 kHz), whose audio-rate recursion
  // would get their slow, forced response wrong (the scheme's static gain is (2/3)(cos θ − cos 2θ)
  // / (2 − 2cos θ), not 1, once θ = ωτ is not small). They are silent and take no impulse.
  std::vector<bool> quasi_static;
  // Fixed-point sweeps per step that solve them at the current dynamic coordinates (each one more
  // remainder evaluation), from the previous step's solution. 1 converges them to about 1e-4 of
  // the backbone's shift on the plate (+5.774 % against +5.776 % at 2 and 3 sweeps, w/h = 1);
  // 0 lags them one step, which dissipates energy (70 % in four periods there): tests only.
  int quasi_static_sweeps = 1;
  // Then more sweeps (each one more evaluation), at most max_extra_sweeps per step, while the
  // static residual ‖λ_d q_d + r_d(q)‖ / ‖λ_d q_d‖ is above quasi_static_tolerance; and the sweeps
  // relaxed, q_d ← q_d + ω(−r_d/λ_d − q_d), ω halved whenever a sweep raises the residual (false:
  // ω = 1 always, the plain sweep, for the tests). 1e-2 costs the default basis 0.001–0.04 extra
  // sweeps per step on the small can at w/h = 1–8, the derivatives of 16 0.2–0.3 at w/h = 4–8.
  double quasi_static_tolerance = 1e-2;
  int max_extra_sweeps = 8;
  bool relax_quasi_static = true;
  // More listeners: the same motion heard through these transfers as well (one channel each,
  // in NonlinearSynthesisResult::extra_samples), so the integration runs once for all of them.
  std::vector<Eigen::VectorXcd> extra_transfers;
  // A moving object: when set, channel c hears varying_transfers[c] ([r, blocks + 1], column b
  // at the start of block b, linearly interpolated within it, transfer_block samples per block)
  // instead of the fixed transfers (one matrix per channel: `transfer`, then the extras).
  std::vector<Eigen::MatrixXcd> varying_transfers;
  int transfer_block = 0;
};

struct NonlinearSynthesisResult {
  std::vector<double> samples;    // Σ_i Re{c_i q̂_i} at the output rate
  std::vector<std::vector<double>> extra_samples;  // through options.extra_transfers
  std::vector<double> energy;     // E per output sample (record_energy)
  Eigen::VectorXd peak_mode_energy;  // max over time of ½ ω_i² |q̂_i|², per mode
  double input_energy = 0, max_energy = 0;
  double max_remainder_energy = 0;   // max V(q) (how nonlinear the motion was)
  int substeps = 1;                  // sub-steps per sample the finished run used
  long long extra_sweeps = 0;        // quasi-static sweeps beyond quasi_static_sweeps, all steps
};

// Every dynamic mode must be underdamped (d_i/2 < ω_i); modes above the output Nyquist frequency are
// integrated (they couple) but not heard (c_i is ignored for them).
NonlinearSynthesisResult synthesize_nonlinear(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                              const Eigen::VectorXcd& transfer, int num_samples,
                                              const RemainderFunction& remainder,
                                              const NonlinearSynthesisOptions& options = {});

}  // namespace shellsound
