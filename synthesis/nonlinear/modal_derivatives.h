#pragma once
// Basis augmentation with modal derivatives (Barbič & James 2005). Linear bending modes alone
// cannot represent the in-plane motion that accompanies a large deflection of a curved shell, so
// a reduced model built on them locks: it stiffens far more than the shell does (on a small can
// at peak deflection h, +33 % on the fundamental against −0.05 % for the full-order model). The
// derivative of mode j's shape as mode i is excited,
//   K ψ_ij = −(∂K/∂q · φ_i) φ_j   (∂K/∂q·φ_i by central differences of the exact Hessian),
// spans that motion. The ψ are made M-orthogonal to the rigid motions and to the modes (hence
// also K-orthogonal to the modes, which are eigenvectors), then Rayleigh–Ritz diagonalizes
// K and M on their span, so the augmented basis keeps Uᵀ K U diagonal and Uᵀ M U = I and every
// column stays an exact oscillator of the synthesizer.
#include "modal/modal_model.h"
#include "synthesis/nonlinear/reduced_forces.h"

namespace shellsound {

struct ModalDerivativeOptions {
  int source_modes = 4;       // derivatives ψ_ij for 0 <= i <= j < source_modes
  double relative_drop = 1e-8;  // drop Ritz vectors whose M-norm before normalization is below this
};

// Returns basis with the derivative vectors appended (mode_index −1, their Ritz eigenvalues).
ReducedBasis augment_with_modal_derivatives(const ModalModel& model, const ReducedBasis& basis,
                                            const ModalDerivativeOptions& options = {});

// The basis a cubature rule is trained on and used with: the first num_modes modes (<= 0: all),
// plus the modal derivatives of the first derivative_source_modes of them (0: none). Deterministic,
// so synthesis rebuilds exactly the basis the rule was trained for.
ReducedBasis cubature_basis(const ModalModel& model, int num_modes, int derivative_source_modes);

}  // namespace shellsound
