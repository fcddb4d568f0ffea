#pragma once
// Identification of solid modes by shape: the fraction of a mode's vertex-lumped mass norm
// captured by a family of fields (least squares), for the bar's bending, axial and torsion fields
// and the sphere's degree-2 toroidal and spheroidal ones; a family's modes are then matched, in
// ascending frequency, with its reference frequencies (by shape, not by the nearest frequency:
// docs/theory.md §4.5).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "modal/modal_model.h"

namespace shellsound {

// A mode belongs to a family when this fraction of its (vertex-lumped) mass norm lies in the
// family's fields; the captured fractions are reported next to every match.
constexpr double kIdentifyFraction = 0.9;

struct ModeMatch {
  std::string family;  // "bending", "axial", "torsion", "T2", "S2"
  int order = 0;       // 1, 2, 3 (bars); 1..5 multiplet member (spheres)
  int mode = -1;       // index in the model, -1 when not found
  double captured = 0; // fraction of the mode's mass norm in the family's fields
  double reference_hz = 0, computed_hz = 0, error = 0;  // error = computed / reference − 1
};

// Vertex-lumped mass: ρ V_e / 4 to each vertex of each tetrahedron.
Eigen::VectorXd vertex_weights(const ModalModel& model, double* volume);

// Fraction of ‖φ‖²_W in span(B): ‖P φ‖²_W / ‖φ‖²_W, least squares in the W-weighted norm.
// B: [3N, k] with rows v*3 + component.
double captured_fraction(const RowMatrixX3d& phi, const Eigen::VectorXd& w, const Eigen::MatrixXd& B);

// Bar fields along x ∈ [0, L], ξ = 2x/L − 1, Legendre P_0..P_K(ξ) (normalized, P̄_k^0 ∝ P_k, from
// acoustics/spherical_functions.h; only their span matters to captured_fraction):
//   bending across h: (0, 0, P_k);  axial: (P_k, 0, 0);  torsion: P_k (0, −z, y).
Eigen::MatrixXd bar_fields(const RowMatrixX3d& X, double L, const std::string& family, int K = 12);

// Sphere fields of degree 2 about c, radius a: with P the five harmonic quadratics,
//   toroidal (T₂): (r/a)^{2j} x × ∇P;   spheroidal (S₂): (r/a)^{2j} ∇P and (r/a)^{2j} P x / a², j = 0..3.
Eigen::MatrixXd sphere_fields(const RowMatrixX3d& X, const Eigen::Vector3d& c, double a, bool toroidal);

// Assigns orders 1.. to the modes of one family (in ascending frequency) and compares them: a mode
// is the family's when captured[mode] >= kIdentifyFraction; references left without a mode are
// reported with mode -1 and an infinite error.
void match_family(const ModalModel& model, const std::vector<double>& captured, const std::string& family,
                  const std::vector<double>& reference_hz, std::vector<ModeMatch>* out);

}  // namespace shellsound
