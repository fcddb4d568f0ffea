#include "synthesis/nonlinear/full_order_shell.h"

#include <cmath>
#include <string>

#include "common/error.h"
#include "common/log.h"
#include "modal/sparse_factor.h"

namespace shellsound {

FullOrderResult integrate_full_order(const ShellEnergy& energy, const Eigen::SparseMatrix<double>& M,
                                     const Eigen::VectorXd& v0, const FullOrderOptions& o,
                                     const std::function<void(long, double, const Eigen::VectorXd&)>& observer) {
  const double t_start = wall_seconds();
  const int n = energy.num_dofs();
  if (M.rows() != n || v0.size() != n) throw std::invalid_argument("integrate_full_order: sizes differ");
  const double h = o.time_step;
  const Eigen::SparseMatrix<double> K0 = energy.rest_stiffness();
  const Eigen::SparseMatrix<double> C = o.mass_damping * M + o.stiffness_damping * K0;
  const bool damped = o.mass_damping != 0 || o.stiffness_damping != 0;
  const Eigen::SparseMatrix<double> Mdyn = (4.0 / (h * h)) * M + (damped ? Eigen::SparseMatrix<double>((2.0 / h) * C)
                                                                        : Eigen::SparseMatrix<double>(n, n));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), v = v0, a = Eigen::VectorXd::Zero(n);
  FullOrderResult res;
  res.energy_start = 0.5 * v.dot(M * v) + energy.energy(q);
  CholmodFactor factor(CholmodFactor::Kind::simplicial_ldlt);
  // The tangent (4/h² M + 2/h C + ∇²W) is kept, factorized, across iterations and steps while
  // Newton still contracts fast with it (each step at most 1/4 of the one before; the residual is
  // exact, so a stale tangent changes the iteration count, not the solution), and is re-assembled
  // at the current iterate when it does not.
  bool stale = true;
  if (observer) observer(0, 0.0, q);
  for (long step = 1; step <= o.steps; ++step) {
    // Predictor: q_{n+1} = q_n + h v_n + h²/4 a_n (the Newmark update with a_{n+1} = a_n).
    Eigen::VectorXd x = q + h * v + 0.25 * h * h * a;
    int it = 0;
    double last_step = 0;
    for (;; ++it) {
      const Eigen::VectorXd a_new = (4.0 / (h * h)) * (x - q) - (4.0 / h) * v - a;
      const Eigen::VectorXd v_new = v + 0.5 * h * (a + a_new);
      Eigen::VectorXd residual = M * a_new + energy.gradient(x);
      if (damped) residual += C * v_new;
      const bool fresh = stale || !o.reuse_tangent;
      if (fresh) {
        const Eigen::SparseMatrix<double> J = Mdyn + energy.hessian(x);
        factor.factor(J);
        stale = false;
        ++res.tangents;
      }
      Eigen::VectorXd dx(n);
      const Eigen::VectorXd rhs = -residual;
      factor.solve(rhs.data(), dx.data());
      x += dx;
      if (!dx.allFinite()) throw NumericalError("full-order Newmark: Newton step is not finite at step " + std::to_string(step));
      // Converged, or stalled at rounding level (the step no longer halves once it is 1e-6 of q,
      // with a tangent just assembled: a stale one's slow contraction is not a stall).
      const double step_norm = dx.norm(), scale = std::max(x.norm(), 1e-300);
      if (step_norm <= o.newton_tolerance * scale) break;
      if (fresh && it >= 2 && step_norm <= 1e-6 * scale && step_norm > 0.5 * last_step) break;
      if (it >= 1 && step_norm > 0.25 * last_step) stale = true;
      last_step = step_norm;
      if (it + 1 >= o.max_newton_iterations)
        throw NumericalError("full-order Newmark: Newton did not converge in " + std::to_string(o.max_newton_iterations) +
                             " iterations at step " + std::to_string(step) + "; lower the time step");
    }
    res.max_newton_iterations_used = std::max(res.max_newton_iterations_used, it + 1);
    res.newton_iterations += it + 1;
    const Eigen::VectorXd a_new = (4.0 / (h * h)) * (x - q) - (4.0 / h) * v - a;
    v += 0.5 * h * (a + a_new);
    a = a_new;
    q = x;
    if (observer) observer(step, double(step) * h, q);
    res.steps = step;
  }
  res.energy_end = 0.5 * v.dot(M * v) + energy.energy(q);
  res.seconds = wall_seconds() - t_start;
  return res;
}

}  // namespace shellsound
