#include "synthesis/nonlinear/modal_derivatives.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "common/error.h"
#include "common/log.h"
#include "modal/shell_energy.h"
#include "modal/sparse_factor.h"
#include "synthesis/nonlinear/element_kernel.h"
#include "synthesis/nonlinear/reduced_forces.h"

namespace shellsound {
ReducedBasis augment_with_modal_derivatives(const ModalModel& model, const ReducedBasis& basis,
                                            const ModalDerivativeOptions& opt) {
  const ShellEnergy energy(model.mesh, model.material, BendingModel::midedge,
                           parse_membrane_model(model.membrane_model));
  const int n = energy.num_dofs();
  if (basis.U.rows() != n) throw std::invalid_argument("augment_with_modal_derivatives: basis of another model");
  const int p = std::min(opt.source_modes, basis.dimension());
  const Eigen::SparseMatrix<double> K = energy.rest_stiffness();
  const Eigen::SparseMatrix<double> M = energy.mass_matrix(MassModel::lumped);
  // (K + μM) ψ = rhs: μ = 1e-6 λ_1 makes the free body's K definite; the rigid part it lets in
  // is projected out below, and the shift changes the rest by O(μ/λ).
  const double mu = 1e-6 * basis.eigenvalues[0];
  CholmodFactor factor(CholmodFactor::Kind::supernodal_llt);
  factor.factor(Eigen::SparseMatrix<double>(K + mu * M));

  // Right-hand sides (∂K·φ_i)φ_j = T(φ_i, φ_j), T the symmetric bilinear form of the gradient's
  // second derivative at rest: ρ(u) = g(u) − K u = ½ T(u, u) + O(|u|³), so with
  // S(a) = [ρ(εa) + ρ(−εa)] / ε² = T(a, a) + O(ε²) (the odd orders cancel),
  // T(φ_i, φ_i) = S(φ_i) and T(φ_i, φ_j) = [S(φ_i + φ_j) − S(φ_i − φ_j)] / 4. Each S is two passes
  // of the element kernel (about 8 ms on 20k triangles) where differencing assembled Hessians took
  // about 6 s per source mode; ε a peaks at 1e-3 h (truncation below 1e-6, roundoff relative).
  const ShellRemainderKernel kernel(model);
  const double h = model.material.thickness;
  const int nv3 = 3 * model.mesh.num_vertices();
  auto S = [&](const Eigen::VectorXd& a) {
    const double eps = 1e-3 * h / a.head(nv3).cwiseAbs().maxCoeff();
    return Eigen::VectorXd((kernel.remainder_in_full_space(eps * a) + kernel.remainder_in_full_space(-eps * a)) /
                           (eps * eps));
  };
  std::vector<Eigen::VectorXd> psi;
  for (int i = 0; i < p; ++i) {
    const Eigen::VectorXd& phi_i = basis.U.col(i);
    for (int j = i; j < p; ++j) {
      const Eigen::VectorXd& phi_j = basis.U.col(j);
      const Eigen::VectorXd T = i == j ? S(phi_i) : Eigen::VectorXd((S(phi_i + phi_j) - S(phi_i - phi_j)) / 4);
      const Eigen::VectorXd rhs = -T;
      Eigen::VectorXd x(n);
      factor.solve(rhs.data(), x.data());
      psi.push_back(x);
    }
  }
  // M-orthogonal to the rigid motions and to the modes (twice, for rounding).
  const Eigen::MatrixXd R = energy.rigid_motions();
  const Eigen::MatrixXd MR = M * R, MU = M * basis.U;
  const Eigen::MatrixXd RtMR_inv = (R.transpose() * MR).inverse();
  for (auto& x : psi)
    for (int pass = 0; pass < 2; ++pass) {
      x -= R * (RtMR_inv * (MR.transpose() * x));
      x -= basis.U * (MU.transpose() * x);
    }
  // Rayleigh–Ritz on span(ψ): K_r y = λ M_r y.
  Eigen::MatrixXd P(n, Eigen::Index(psi.size()));
  for (size_t c = 0; c < psi.size(); ++c) P.col(Eigen::Index(c)) = psi[c] / std::sqrt(psi[c].dot(M * psi[c]));
  const Eigen::MatrixXd MP = M * P, KP = K * P;
  Eigen::MatrixXd Mr = P.transpose() * MP, Kr = P.transpose() * KP;
  Mr = 0.5 * (Mr + Mr.transpose());
  Kr = 0.5 * (Kr + Kr.transpose());
  // Drop the directions M cannot see (a dependent set): eigen-decompose M_r first.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> me(Mr);
  std::vector<int> keep;
  for (int c = 0; c < me.eigenvalues().size(); ++c)
    if (me.eigenvalues()[c] > opt.relative_drop * me.eigenvalues().maxCoeff()) keep.push_back(c);
  Eigen::MatrixXd W(Mr.rows(), Eigen::Index(keep.size()));
  for (size_t c = 0; c < keep.size(); ++c)
    W.col(Eigen::Index(c)) = me.eigenvectors().col(keep[c]) / std::sqrt(me.eigenvalues()[keep[c]]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ke(W.transpose() * Kr * W);
  const Eigen::MatrixXd Y = P * (W * ke.eigenvectors());

  ReducedBasis out = basis;
  const int r0 = basis.dimension(), extra = int(Y.cols());
  out.U.conservativeResize(Eigen::NoChange, r0 + extra);
  out.U.rightCols(extra) = Y;
  out.eigenvalues.conservativeResize(r0 + extra);
  out.eigenvalues.tail(extra) = ke.eigenvalues();
  for (int c = 0; c < extra; ++c) out.mode_index.push_back(-1);
  spdlog::info("modal derivatives: {} vectors from {} modes, Ritz frequencies {:.4g}..{:.4g} Hz", extra, p,
               std::sqrt(std::max(0.0, ke.eigenvalues().minCoeff())) / (2 * M_PI),
               std::sqrt(std::max(0.0, ke.eigenvalues().maxCoeff())) / (2 * M_PI));
  return out;
}

ReducedBasis cubature_basis(const ModalModel& model, int num_modes, int derivative_source_modes) {
  ReducedBasis basis = modal_basis(model, num_modes);
  if (derivative_source_modes <= 0) return basis;
  if (derivative_source_modes > basis.dimension())
    throw InputError("--derivatives " + std::to_string(derivative_source_modes) + ": the basis has only " +
                         std::to_string(basis.dimension()) + " modes",
                     "give at most the number of modes");
  ModalDerivativeOptions o;
  o.source_modes = derivative_source_modes;
  return augment_with_modal_derivatives(model, basis, o);
}

}  // namespace shellsound
