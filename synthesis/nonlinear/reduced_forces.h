#pragma once
// Reduced nonlinear internal forces of a thin shell (issue 4, item 1; formulas.md §5.3, §6.6).
//
// In the reduced basis U (columns in ShellEnergy's q-space: vertex displacements, then mid-edge
// director angles) the displacement is u = U q. Each element e (a triangle: membrane + mid-edge
// bending, 21 local slots) contributes its energy W_e(u_e), u_e = U_e q the element's rows of U.
// The linear part of the reduced force is Λ q exactly (Uᵀ K U = Λ for mass-normalized modes), so
// the integrators need only the nonlinear remainder, formed per element so that it vanishes to
// second order whatever the cubature weights:
//
//   V(q)     = Σ_e w_e [ W_e(U_e q) − ½ (U_e q)ᵀ K_e (U_e q) ],      K_e = ∇²W_e(0),
//   force(q) = ∇V(q) = Σ_e w_e U_eᵀ ( g_e(U_e q) − K_e U_e q ),      g_e = ∇W_e,
//
// and the equations of motion read  q̈ + D q̇ + Λ q = Uᵀ f_ext − force(q).
//
// Element energies: W_e = k_m Ā ε_mᵀ P ε_m + k_b Ā ε_bᵀ P ε_b (the same energy as ShellEnergy's
// triangle terms, §5.1–5.2), with ε the three edge values of the Green strain (membrane) and of
// the change of the second fundamental form (bending), and P the 3×3 quadratic form
// Q(ε) = (1−ν) tr(M²) + ν (tr M)², M = ā⁻¹ B(ε). Since ε(0) = 0, K_e = 2 k Ā J(0)ᵀ P J(0): K_e u
// needs only J(0) u, which for the membrane is ē_k·(u_{k+2} − u_{k+1}) and for bending the stored
// 3×21 rest Jacobian, instead of a 21×21 matrix per element. Both strains are computed in
// perturbation form (no x̄ + u − x̄ cancellation), so the remainder keeps its O(|q|²) behaviour
// down to deflections of 1e-8 h and below; gradients by a hand-written reverse pass.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "modal/modal_model.h"

namespace shellsound {

// The reduced basis in ShellEnergy q-space: column j = mode mode_index[j] of the modal model
// (-1 for augmentation vectors). eigenvalues[j] = λ of that column (Uᵀ K U = diag(eigenvalues)).
struct ReducedBasis {
  Eigen::MatrixXd U;
  Eigen::VectorXd eigenvalues;
  std::vector<int> mode_index;
  int dimension() const { return int(U.cols()); }
};

// The first num_modes modes of the model (num_modes <= 0: all) as q-space vectors
// [vec(shapes[i]) row-major; edge_angles.row(i)]. Throws InputError for models the shell energy
// cannot evaluate (solids, the hinge bending model, missing edge angles) or num_modes > r.
ReducedBasis modal_basis(const ModalModel& model, int num_modes);

// Potential and force of the nonlinear remainder (see above).
class ReducedRemainder {
 public:
  virtual ~ReducedRemainder() = default;
  virtual int dimension() const = 0;
  // Returns V(q); writes force = ∇V(q) (size dimension()) when force is not null.
  virtual double evaluate(const Eigen::VectorXd& q, Eigen::VectorXd* force) const = 0;
};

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

// All elements with weight 1: the exact reduced remainder. Evaluated as the baseline:
// u = U q (all dofs), every element's kernel, then force = Uᵀ g.
std::unique_ptr<ReducedRemainder> make_exact_remainder(const ModalModel& model, const ReducedBasis& basis);

// The cubature rule of a *.cubature.h5 file (synthesis/nonlinear/cubature.h reads and writes it).
struct CubatureRule {
  std::vector<int> elements;   // element indices (ShellEnergy numbering: triangles first)
  std::vector<double> weights; // w_e >= 0
  int num_modes = 0;           // r of the basis it was trained for (modes + augmentation vectors)
  int derivative_source_modes = 0;  // > 0: the basis is modes + their modal derivatives (synthesis/nonlinear/modal_derivatives.h)
  std::vector<int> mode_index; // the basis columns' modes (as ReducedBasis::mode_index)
  // Errors (formulas.md §6.4): on the training poses, on held-out poses at the training
  // magnitude and at twice it.
  double training_error = 0, holdout_error = 0, holdout_error_2x = 0;
  // Training poses' peak vertex deflection range (m) and the shell thickness h it was set from.
  double deflection_min = 0, deflection_max = 0, thickness = 0;
  int poses = 0, holdout_poses = 0, candidates = 0;
  double tolerance = 0;
  int max_points = 0;
  unsigned long long seed = 0;
  double training_seconds = 0;
  std::vector<int> history_points;      // error after each greedy step
  std::vector<double> history_error;
  std::string source_modes_sha256, code_version, created_by;
  int num_points() const { return int(elements.size()); }
};

// How the cubature points' rows of U are stored. float32 rounds each entry to float (relative
// error ≤ 2⁻²⁴ ≈ 6e-8) and halves the memory streamed per evaluation (12.0 MB instead of 23.0 MB
// at r = 200, C = 800). On AVX-512 CPUs the gather and each point's scatter then run in float
// arithmetic too (16 lanes, no conversions; each point's sums are added into the force in double);
// elsewhere the arithmetic stays double. The remainder force sums element forces that largely
// cancel, which amplifies the rounding; storing each element's vertex rows relative to its first
// vertex (synthesis/nonlinear/reduced_forces.cpp) cut that from 3.7e-5 to 2.8e-6 relative to the float64
// force on the default can (r = 200). The tests bound it, also against the float64 potential's
// gradient, far below the cubature error itself; the energy of a hard hit drifts as with float64
// rows (test NonlinearShell.EnergyOverOneHundredThousandStepsExactAndCubature).
enum class CubatureStorage { float64, float32 };

// Σ_{e in rule} w_e (...) with the per-point data laid out contiguously: for each point, its
// rows of U (only the used slots, its first vertex's rows subtracted from the other vertices'
// and not stored: 18 rows for an interior element; each r values, row-major, float rows padded
// to 64-byte lines on AVX-512) in one arena, in point order, and
// the rest data (ShellElementRest, about 1.5 KB) in a parallel array. The points are ordered in
// batches of eight interior elements (three flaps), whose rest data is also packed lane by lane
// for the AVX-512 kernel (synthesis/nonlinear/remainder_kernel.h); boundary elements and the last few go
// one by one. One pass streams the arena once: per batch, gather u_e = U_e q for its eight
// points, one packed kernel call, scatter force += w U_eᵀ ρ while those rows are still in L2
// (8 × 18 × 208 values: 120 KB in float32 at r = 200).
// Throws InputError when the rule was trained for another basis.
std::unique_ptr<ReducedRemainder> make_cubature_remainder(const ModalModel& model, const ReducedBasis& basis,
                                                          const CubatureRule& rule,
                                                          CubatureStorage storage = CubatureStorage::float64);

}  // namespace shellsound
