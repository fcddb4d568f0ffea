#pragma once
// Linear modal analysis of a solid on tetrahedra (deal.II inside solid_modes_dealii.cpp): the
// elastic stiffness and consistent mass of FE_SimplexP(p)³, the same generalized eigen-solve as
// the shells (negative shift, 6 rigid modes per piece removed and counted, backward errors), and
// the modal model whose shapes are the FE field at the mesh vertices.
//
//   K_ij = ∫_Ω λ (∇·φ_i)(∇·φ_j) + 2μ ε(φ_i) : ε(φ_j) dV,   M_ij = ∫_Ω ρ φ_i · φ_j dV,
//   λ = Eν / ((1+ν)(1−2ν)), μ = E / (2(1+ν))  (Lamé constants),   K φ = ω² M φ.
//
// Rayleigh damping C = αM + βK comes with the material (its mass_damping, stiffness_damping).
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "meshes/tetrahedralize.h"
#include "modal/eigen_solve.h"
#include "modal/modal_model.h"

namespace shellsound {

struct SolidModesOptions {
  int fe_degree = 2;  // 2: quadratic (default; linear tetrahedra lock in bending), 1: linear
  EigenSolveOptions solve;  // expected_rigid_modes is set from the mesh (6 per piece)
};

struct SolidModesReport {
  EigenSolveResult solve;  // vectors moved into the model (cleared here)
  double assembly_seconds = 0;
  long long unknowns = 0, tetrahedra = 0;
  double total_mass = 0;  // tᵀ M t for a unit translation t: ρ V, a check of the mass matrix
};

// The assembled system, for studies that need more than the model.
struct SolidSystem {
  Eigen::SparseMatrix<double> K, M;   // full symmetric
  Eigen::MatrixXd rigid_motions;      // 6 columns per piece (translations, rotations)
  // vertex_dofs(v, c): the unknown of component c at mesh vertex v (Lagrange: the FE field there).
  Eigen::Matrix<long long, Eigen::Dynamic, 3, Eigen::RowMajor> vertex_dofs;
  double seconds = 0;
};

// Throws std::invalid_argument for fe_degree outside 1..3 and a non-positive mesh.
SolidSystem assemble_solid_system(const TetMesh& mesh, const Material& material, int fe_degree);

// Material thickness is ignored (0 in the model). The model holds all tetrahedron vertices in
// /mesh/vertices, the outward surface triangles, the tetrahedra, kind "solid", closed, fe_degree.
ModalModel compute_solid_modes(const TetMesh& mesh, const Material& material, const SolidModesOptions& options,
                               SolidModesReport* report = nullptr);

}  // namespace shellsound
