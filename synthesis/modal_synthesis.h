#pragma once
// Linear modal synthesis (docs/theory.md §6.6, §7.1): every mode is the damped oscillator
//   q̈_i + d_i q̇_i + λ_i q_i = φ_iᵀ f_ext,
// struck by impulses. An impulse J at t0 gives q_i(t) = J_i/ω_d,i e^{-d_i(t-t0)/2} sin(ω_d,i (t-t0)),
// J_i = φ_i(v)·J, ω_d = sqrt(λ - d²/4), and its analytic signal in the maps' e^{-iωt} convention
//   q̂_i(t) = q_i − i H[q_i] = (i J_i/ω_d) e^{μ_i (t-t0)},   μ_i = −d_i/2 − i ω_d,i
// (Re q̂ = q exactly). The listener hears p(t_n) = Σ_i Re{c_i q̂_i(t_n)} with c_i the complex
// transfer of mode i (docs/theory.md §0): each term y_i,n = Re{s_i z_i^n} obeys the exact two-pole
// recursion y_n = 2 Re(z) y_{n-1} − |z|² y_{n-2}, z = e^{μ h}, stable for any step, so synthesis
// costs two multiply-adds per mode and sample and is exact to rounding (no discretization error).
// Impulses between samples enter through the same closed form (the recursion's state is set to
// the new free solution's values at the two previous samples), so their times are not rounded.
#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

namespace shellsound {

// Decaying modes reach subnormal numbers within seconds, and arithmetic on them is about 100x
// slower: while this guard lives, the thread flushes them to zero (SSE FTZ and DAZ; values below
// 1e-308 are inaudible). The previous mode is restored on destruction.
class FlushDenormals {
 public:
  FlushDenormals();
  ~FlushDenormals();
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned saved_;
};

struct ModalOscillators {
  Eigen::VectorXd lambda;   // λ_i = ω_i² (1/s²)
  Eigen::VectorXd damping;  // d_i (1/s): material α + β λ_i plus radiation damping
  double sample_rate = 44100;
};

// One impulse in modal coordinates: the modal velocity jumps by `modal` (J_i = φ_iᵀ J) at `time`.
struct ModalImpulse {
  double time = 0;
  Eigen::VectorXd modal;
};

// Which modes can ring at this sample rate: underdamped (d_i/2 < ω_i) and with ω_d below
// Nyquist (a mode above it would alias). Returns a reason per dropped mode ("" when kept).
std::vector<std::string> modes_that_cannot_ring(const ModalOscillators& osc);

// p_n = Σ_i Re{c_i q̂_i(t_n)}, t_n = n / sample_rate, n = 0..num_samples-1, for the modes where
// modes_that_cannot_ring is "" (the others contribute nothing). Impulse times must be >= 0.
std::vector<double> synthesize_linear(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                      const Eigen::VectorXcd& transfer, int num_samples);

// The same sum, one term at a time with complex arithmetic and no recursion: the reference the
// tests and the benchmark compare the fast kernel with.
std::vector<double> synthesize_linear_reference(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                                const Eigen::VectorXcd& transfer, int num_samples);

// The same sum with a transfer that changes over time (a moving object: the listener's direction
// in the body frame follows it): transfer.col(b) holds c_i at the start of block b (block samples
// long), linearly interpolated within it; [modes, ceil(num_samples / block) + 1]. Each mode is its
// exact one-pole complex recursion q̂_{n+1} = e^{μh} q̂_n, so only the transfer is interpolated.
std::vector<double> synthesize_linear_varying(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                              const Eigen::MatrixXcd& transfer, int block, int num_samples);

}  // namespace shellsound
