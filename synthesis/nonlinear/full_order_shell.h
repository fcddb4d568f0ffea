#pragma once
// The full-order reference for the reduced nonlinear model (small meshes, ≤ 2k triangles): the
// same discrete shell energy W (modal/shell_energy.h) integrated in the full space q (vertex
// displacements and mid-edge angles) with implicit Newmark (average acceleration, unconditionally
// stable, period error (ωh)²/12):
//   M a_{n+1} + C v_{n+1} + ∇W(q_{n+1}) = 0,   C = α M + β K̄ (K̄ the stiffness at rest),
//   a_{n+1} = 4/h² (q_{n+1} − q_n) − 4/h v_n − a_n,   v_{n+1} = v_n + h/2 (a_n + a_{n+1}),
// solved by Newton on (4/h² M + 2/h C + ∇²W) δq = −residual, CHOLMOD LDLᵀ, the tangent re-assembled
// only when Newton stops contracting fast with the one it has.
// The edge angles carry no mass: their rows are the static equilibrium ∂W/∂φ = 0.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>

#include "modal/shell_energy.h"

namespace shellsound {

struct FullOrderOptions {
  double time_step = 1.0 / 44100;
  long steps = 1000;
  double mass_damping = 0, stiffness_damping = 0;  // α (1/s), β (s)
  double newton_tolerance = 1e-9;                   // on ‖δq‖ / max(‖q‖, tiny)
  int max_newton_iterations = 25;
  bool reuse_tangent = true;  // keep the factorized tangent while Newton contracts 4× per iteration
};

struct FullOrderResult {
  long steps = 0;
  int max_newton_iterations_used = 0;
  long newton_iterations = 0, tangents = 0;  // in all; tangents: Hessian assemblies and factorizations
  double energy_start = 0, energy_end = 0;  // ½ vᵀMv + W(q), undamped check
  double seconds = 0;
};

// From q = 0 with velocity v0 (q-space); observer(step, t, q) after every step (and at step 0).
FullOrderResult integrate_full_order(const ShellEnergy& energy, const Eigen::SparseMatrix<double>& mass,
                                     const Eigen::VectorXd& v0, const FullOrderOptions& options,
                                     const std::function<void(long, double, const Eigen::VectorXd&)>& observer);

}  // namespace shellsound
