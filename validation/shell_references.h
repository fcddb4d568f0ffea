#pragma once
// Exact references for thin-shell and plate modes (docs/theory.md §4), and the
// shape measures that identify a computed mode with a family of exact ones.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "meshes/tri_mesh.h"
#include "modal/material.h"

namespace shellsound {

// ---- free thin spherical shell, mid-radius R (§4.1, §4.5) ----
// Lower (flexural-membrane) branch of Hayek/Wilkinson's bending-corrected equation, n >= 2, Hz.
double sphere_lower_branch_hz(int n, double radius, const Material& m);
// Torsional branch ω² = E (n-1)(n+2) / (2(1+ν) ρ R²), n >= 2, Hz.
double sphere_torsional_hz(int n, double radius, const Material& m);
// Breathing mode f0 = sqrt(2E / (ρ(1-ν))) / (2πR), Hz.
double sphere_breathing_hz(double radius, const Material& m);

// ---- Kirchhoff plates (§4.2, §4.3): ω = λ² sqrt(D / (ρ h)) / L², L = radius or side ----
double plate_frequency_hz(double lambda_squared, double length, const Material& m);

// ---- identification on a sphere centred at the origin ----
// Fractions of a displacement field's radial part per spherical-harmonic degree 0..max_degree,
// relative to the (area-weighted) squared norm of the radial displacement: fraction[n] =
// Σ_m c_nm² / ∫ u_r² dΩ with c the least-squares coefficients on orthonormal real harmonics.
std::vector<double> radial_degree_fractions(const TriMesh& mesh, const RowMatrixX3d& shape, int max_degree);
// Fraction of the field's M-norm (area-weighted) in its radial component.
double radial_fraction(const TriMesh& mesh, const RowMatrixX3d& shape);
// Fraction of the M-norm in uniform radial displacement (the breathing shape).
double breathing_fraction(const TriMesh& mesh, const RowMatrixX3d& shape);
// The five degree-2 toroidal fields x × ∇p as columns of 3N-vectors.
Eigen::MatrixXd torsional2_fields(const TriMesh& mesh);

// How a set of computed modes represents an exact mode shape t: the coefficients c_i = φ_iᵀ M t
// of t on the (M-orthonormal) modes give the captured fraction Σ c_i² / tᵀMt and the
// frequency of t's Rayleigh quotient on them, sqrt(Σ c_i² λ_i / Σ c_i²) / 2π. Unlike per-mode
// identification this stays meaningful where a discretization couples an exact family to a
// nearly degenerate other one (the modes then hybridize, the subspace does not change).
struct FieldMatch {
  double captured = 0;
  double frequency_hz = 0;
};
// vertex_mass: the model's mass matrix on the vertex coordinates (3N × 3N).
FieldMatch match_field(const Eigen::SparseMatrix<double>& vertex_mass, const std::vector<RowMatrixX3d>& shapes,
                       const Eigen::VectorXd& eigenvalues, const Eigen::VectorXd& field);

// Vertex areas (a third of each adjacent triangle): the lumped-mass weights up to ρh.
Eigen::VectorXd vertex_areas(const TriMesh& mesh);

}  // namespace shellsound
