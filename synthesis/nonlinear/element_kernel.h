#pragma once
// The per-element kernel of the reduced nonlinear remainder (synthesis/nonlinear/reduced_forces.h;
// docs/theory.md §5, §12.2): every triangle's rest data, laid out flat, and its energy, gradient
// and remainder.
//
// Element energies: W_e = k_m Ā ε_mᵀ P ε_m + k_b Ā ε_bᵀ P ε_b (the same energy as ShellEnergy's
// triangle terms, §5.1–5.2), with ε the three edge values of the Green strain (membrane) and of
// the change of the second fundamental form (bending), and P the 3×3 quadratic form
// Q(ε) = (1−ν) tr(M²) + ν (tr M)², M = ā⁻¹ B(ε). Since ε(0) = 0, K_e = 2 k Ā J(0)ᵀ P J(0): K_e u
// needs only J(0) u, which for the membrane is ē_k·(u_{k+2} − u_{k+1}) and for bending the stored
// 3×21 rest Jacobian, instead of a 21×21 matrix per element. Both strains are computed in
// perturbation form (no x̄ + u − x̄ cancellation), so the remainder keeps its O(|q|²) behaviour
// down to deflections of 1e-8 h and below; gradients by a hand-written reverse pass.
//
// The kernels themselves are one template (synthesis/nonlinear/remainder_kernel.h) instantiated
// for one element at a time (element_kernel.cpp) and for eight at once on AVX-512
// (remainder_kernel_avx512.cpp).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "modal/modal_model.h"

namespace shellsound {

// Rest values of the bending pass's intermediates (face normal c/|c|, flap normals, mean
// directions m, edge tangents t, directors d, t × m, cos and sin of ψ̄), so that the bending strain
// is computed from their perturbations: ε_b(u) = s(x̄+u) − s̄ with no cancellation for small u.
// F is double for one element, Lane8 for eight elements side by side (the packed kernel).
template <class F>
struct ShellBendingRestT {
  F c[3], lc, n[3];
  F cf[3][3], lf[3], nf[3][3], mm[3][3], lm[3], m[3][3];
  F lt[3], t[3][3], C[3], S[3], d[3][3], w[3][3];
};

// One triangle element's rest data, laid out flat for the evaluation loops.
template <class F>
struct ElementRestT {
  F x[6][3];           // rest positions: own vertices 0..2, flap vertices 3..5, relative to the centroid
  F ebar[3][3];        // rest edges ē_k = x̄_{k+2} − x̄_{k+1}
  F P[3][3];           // Q(ε) = εᵀ P ε
  F kA_membrane;       // Eh/(2(1−ν²)) · Ā
  F kA_bending;        // Eh³/(24(1−ν²)) · Ā
  F edge_sign[3];      // orientation of edge k's rotation axis (ShellEnergy's convention)
  F rest_offset[3];    // ψ̄_k: this face's rest normal's angle from the shared director
  F J0_bending[3][21]; // ∂ε_b/∂u at rest
  int has_flap[3];
  ShellBendingRestT<F> bend;
};

// Eight elements' values of one field, one AVX-512 register's worth.
struct alignas(64) Lane8 {
  double v[8];
};

using ShellBendingRest = ShellBendingRestT<double>;
using ShellElementRest = ElementRestT<double>;

// Throws InputError for models the element kernel cannot evaluate: not a shell, a bending model
// other than mid-edge, a membrane other than the constant-strain one, or edge angles that do not
// match the modes and the mesh's edges.
void require_midedge_shell(const ModalModel& model);

// The per-element kernels of the remainder, with every element's rest data and q-space dofs.
// Validated against ShellEnergy::element_energy / element_gradient in the tests.
class ShellRemainderKernel {
 public:
  explicit ShellRemainderKernel(const ModalModel& model);
  int num_elements() const { return int(rest_.size()); }
  int num_dofs() const { return num_dofs_; }
  // 21 q-space dofs of element e, -1 for unused slots (boundary triangles have no flap vertex).
  const std::array<int, 21>& element_dofs(int e) const { return dofs_[size_t(e)]; }
  const ShellElementRest& rest(int e) const { return rest_[size_t(e)]; }

  // ρ = g_e(u) − K_e u for the local displacement u (21 slots, 0 in unused ones); returns
  // W_e(u) − ½ uᵀ K_e u. rho may be null (potential only).
  static double remainder(const ShellElementRest& r, const double* u, double* rho);
  // W_e(u) and its gradient g (21 slots; g may be null): the element's full energy.
  static double energy(const ShellElementRest& r, const double* u, double* g);
  // ρ(u) = g(u) − K u summed over every element, for a full q-space displacement u (one element
  // at a time; what the modal derivatives' right-hand sides are differenced from).
  Eigen::VectorXd remainder_in_full_space(const Eigen::VectorXd& u) const;

 private:
  std::vector<ShellElementRest> rest_;
  std::vector<std::array<int, 21>> dofs_;
  int num_dofs_ = 0;
};

// Eight elements at once (all with three flaps): u and rho hold 21 slots of eight lanes; writes
// each lane's W_e − ½uᵀK_e u to potential and returns their sum. rho may be null. AVX-512 only
// (remainder_kernel_avx512.cpp); the caller checks the CPU.
double packed_element_remainder(const ElementRestT<Lane8>& rest, const Lane8* u, Lane8* rho, Lane8* potential);

}  // namespace shellsound
