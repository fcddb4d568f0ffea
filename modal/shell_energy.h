#pragma once
// The discrete thin-shell energy W = W_membrane + W_bending (docs/theory.md §5), with its value,
// gradient and exact Hessian at any deformed state. The modal stiffness is its Hessian at rest;
// the synthesis stage reuses the same element energies for nonlinear forces.
//
// Membrane: StVK on the constant-strain-triangle Green strain (§5.1),
//   W_m = Σ_T Ā_T · Eh/(2(1-ν²)) · [(1-ν) tr(E²) + ν (tr E)²],  E = ½ ā⁻¹(a - ā).
// Bending (default, "midedge"): Kirchhoff–Love with the material's ν (§5.2),
//   W_b = Σ_T Ā_T · Eh³/(24(1-ν²)) · [(1-ν) tr(S²) + ν (tr S)²],  S = ā⁻¹(b - b̄),
// where the second fundamental form b of triangle T comes from unit directors d_j at its three
// edge midpoints (Grinspun et al. 2006; Chen, Wen, Vouga's libshell "midedge angle" family):
// the linear director field with d(m_j) = d_j has the derivative 2(d_{k+1} - d_{k+2}) along the
// edge e_k, so b(e_k, e_k) = 2 e_k·(d_{k+1} - d_{k+2}) for the three edges, which fixes the 2×2
// form. Each director is perpendicular to its edge: the normalized mean of the two face normals,
// rotated about the edge by an angle φ_e that is an extra degree of freedom per edge; each face
// measures it relative to its own rest normal (rotated back by the rest half-dihedral angle), so
// rest triangles are flat in their own frames and creases (the can's bottom edge) are rigid
// folds rather than concentrated curvature. On a flat
// plate this makes the bending part the Morley element (P2, vertex deflections plus mid-edge
// normal slopes), which converges on unstructured meshes; without φ (directors fixed at the
// mean normal) it would not. φ carries no mass and is condensed by the eigen-solve.
// Optional ("hinge"): Grinspun et al. 2003 dihedral-angle energy (§5.2.1); 3x too stiff on plates
// and cylinders, kept for comparison only.
//
// Membrane (optional, "smoothed"): the edge-based smoothed strain of ES-FEM (Liu, Nguyen-Thoi
// and Lam 2009), carried over to the faceted surface: on each edge e the Green strain is the
// area-weighted mean of its two triangles' strains, Ē_e = (Ā_T E_T + Ā_F E_F)/(Ā_T + Ā_F), the
// neighbour's E_F read in T's tangent plane through the rest unfolding of F about e (an isometry,
// so the mean vanishes at rest, under rigid motions, and is exact for uniform strain on any
// mesh); the energy is Σ_e (Ā_T + Ā_F)/3 · ψ(Ē_e), split as Σ_T Σ_{k} Ā_T/3 · ψ(Ē_{e_k}). On a
// boundary edge Ē = E_T. By Jensen's inequality it is never stiffer than the constant-strain
// triangle. Measured (docs/theory.md §9.2): on the geodesic sphere at h/R = 1e-4 its
// lower-branch errors are about 30× smaller than the CST's, but on irregular meshes the mean
// lets mesh-scale radial wrinkles cost too little (two neighbours' opposite strains cancel) and
// they enter the modes, so it is an option, not the default.
//
// Membrane (optional, "curved"): the Green strain of a curved quadratic patch instead of the flat
// facet. The constant-strain triangle measures a normal displacement w's hoop strain through the
// facets' tilt, with an error of first order in h|∇w| that depends on the facets' shapes: on
// irregular meshes of thin curved shells (h/R = 1e-4) it forces mesh-scale radial wrinkles into
// the modes (docs/validation.md, "Very thin spherical shell"). The patch is the P2 triangle through
// the three vertices and three edge nodes p_k = ½(x_{k+1} + x_{k+2}) + δ_k d_k, so
//   x(λ) = Σ_i λ_i x_i + Σ_k 4 λ_{k+1} λ_{k+2} δ_k d_k   (barycentric λ),
// with d_k the edge's mean-normal director (φ not included: the membrane depends on the vertices
// only) and δ_k the sagitta of the edge's normal section, δ̄_k = ē_k·(n̄_{k+2} − n̄_{k+1})/8 at
// rest from vertex normals (Max 1999 weights: exact for vertices on a sphere), carried by the
// deformed edge as δ_k = δ̄_k |e_k|/|ē_k| (so uniform scaling, the breathing mode, stays exact).
// The strain E = ½ ā_j⁻¹(a_j − ā_j) is evaluated at the three edge midpoints j from the patch's
// tangents along the three edge directions, each weighted Ā/3. It vanishes at rest and under
// rigid motions; on flat parts (δ̄ = 0) it is the constant-strain triangle exactly. Creases (the
// can's bottom edge: dihedral angle above kCreaseAngle) split the vertex normals, and their edge
// nodes are lifted along each face's own normal, so a fold stays a fold.
//
// Generalized coordinates q = [u (3N, vertex displacements, m); φ (E edge angles, rad)].
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "meshes/tri_mesh.h"
#include "modal/dual.h"
#include "modal/material.h"

namespace shellsound {

enum class BendingModel { midedge, hinge };
BendingModel parse_bending_model(const std::string& s);  // "midedge" | "hinge"
std::string to_string(BendingModel b);

enum class MembraneModel { cst, smoothed, curved };
// The curved membrane treats an edge whose rest dihedral angle (between its two faces' normals)
// exceeds this as a crease: 30° is above a smooth surface's facet angles on any mesh that
// resolves modes (an 80-triangle icosphere has 18–22°, a 320-triangle one 7–11°) and well below a
// designed fold (the can's bottom edge: 90°).
constexpr double kCreaseAngle = 30.0 * 3.14159265358979323846 / 180.0;
MembraneModel parse_membrane_model(const std::string& s);  // "cst" | "smoothed" | "curved" ("" reads as cst)
std::string to_string(MembraneModel m);

// Lumped: ρhĀ/3 to each vertex of a triangle. Consistent: the P1 mass ρhĀ/12 (1 + δ_ij).
// Lumping lowers the frequencies of under-resolved, mesh-scale modes (on very thin spheres they
// drop below resolved ones), the consistent mass raises them; "averaged" is their mean, whose
// leading dispersion errors cancel for linear elements.
enum class MassModel { lumped, consistent, averaged };
MassModel parse_mass_model(const std::string& s);  // "lumped" | "consistent" | "averaged"
std::string to_string(MassModel m);

// The StVK-type quadratic form of a symmetric 2x2 tensor field given by its values s_k on the
// triangle's edges e_0, e_1, e_2 (e_0 = -(e_1 + e_2)), relative to the rest metric ā:
//   B = [[s_1, (s_0 - s_1 - s_2)/2], [., s_2]] in the basis (e_1, e_2),  M = ā⁻¹ B,
//   Q = (1-ν) tr(M²) + ν (tr M)².
template <class S>
S edge_form_energy(const S ds[3], const Eigen::Matrix2d& abar_inv, double nu) {
  const S b11 = ds[1], b22 = ds[2], b12 = 0.5 * (ds[0] - ds[1] - ds[2]);
  const S m11 = abar_inv(0, 0) * b11 + abar_inv(0, 1) * b12;
  const S m12 = abar_inv(0, 0) * b12 + abar_inv(0, 1) * b22;
  const S m21 = abar_inv(1, 0) * b11 + abar_inv(1, 1) * b12;
  const S m22 = abar_inv(1, 0) * b12 + abar_inv(1, 1) * b22;
  const S tr = m11 + m22;
  const S tr_m2 = m11 * m11 + 2.0 * (m12 * m21) + m22 * m22;
  return (1.0 - nu) * tr_m2 + nu * (tr * tr);
}

class ShellEnergy {
 public:
  // The smoothed membrane needs the mid-edge bending's element stencil (the flap vertices).
  ShellEnergy(const TriMesh& rest_mesh, const Material& material, BendingModel bending = BendingModel::midedge,
              MembraneModel membrane = MembraneModel::cst);

  int num_vertices() const { return num_vertices_; }
  int num_edges() const { return int(topology_.edges.size()); }
  int num_dofs() const;  // 3N (+ E for midedge)
  BendingModel bending_model() const { return bending_; }
  MembraneModel membrane_model() const { return membrane_; }
  const EdgeTopology& topology() const { return topology_; }

  double energy(const Eigen::VectorXd& q) const;
  Eigen::VectorXd gradient(const Eigen::VectorXd& q) const;
  Eigen::SparseMatrix<double> hessian(const Eigen::VectorXd& q) const;
  double membrane_energy(const Eigen::VectorXd& q) const;
  double bending_energy(const Eigen::VectorXd& q) const;
  // The Hessian at rest (q = 0), assembled as Σ_T Jᵀ C J (the strain-curvature terms vanish there).
  Eigen::SparseMatrix<double> rest_stiffness() const;
  // The mass matrix in q-space (zero rows and columns for the edge angles).
  Eigen::SparseMatrix<double> mass_matrix(MassModel model) const;
  // The rigid motions (3 translations, 3 infinitesimal rotations about the centroid) of each
  // connected piece, as columns in q-space (φ = 0: the energy is frame-invariant).
  Eigen::MatrixXd rigid_motions() const;

  // Elements for cubature (synthesis stage): a triangle's membrane + bending terms are one element.
  int num_elements() const;
  // Generalized coordinates element e depends on (-1 where a slot is unused, e.g. no flap vertex).
  std::vector<int> element_dofs(int e) const;
  double element_energy(int e, const Eigen::VectorXd& q) const;
  // Gradient with respect to element_dofs(e) (zeros in unused slots).
  Eigen::VectorXd element_gradient(int e, const Eigen::VectorXd& q) const;

 private:
  struct RestTriangle {
    Eigen::Matrix2d abar_inv;  // inverse rest metric in the edge basis (e1, e2)
    double area;               // Ā
    double s_membrane[3];      // rest |e_k|²
    double s_bending[3];       // rest b(e_k, e_k)
    int flap[3];               // vertex across edge k (opposite vertex k), -1 on the boundary
    int edge[3];               // global edge opposite vertex k
    double edge_sign[3];       // +1 when local e_k = x_{k+2} - x_{k+1} runs from edge.v0 to edge.v1
    double rest_offset[3];     // ψ̄: this face's rest normal's angle from the shared director
    // Smoothed membrane, per edge k with a flap F: Ā_F, the rest |ḡ|² of F's two other edges
    // (ḡ_1 = q - x_{k+1}, ḡ_2 = q - x_{k+2}), and the matrix that takes F's edge values
    // (E(e_k, e_k), E(g_1, g_1), E(g_2, g_2)) to E_F on T's three edges (rest unfolding).
    double flap_area[3];
    double s_flap[3][2];
    double flap_to_triangle[3][3][3];
    // Curved membrane: the rest sagittas δ̄_k and |ē_k|, whether edge k is a crease (its node
    // lifted along this face's normal), and at each edge midpoint j the rest patch's squared
    // tangents |D_i x̄|² along the three edge directions and its inverse metric in (D_1, D_2).
    double sagitta[3];
    double rest_length[3];
    bool crease[3];
    double s_patch[3][3];
    Eigen::Matrix2d abar_inv_patch[3];
  };
  struct RestHinge {
    int v[4];  // a, b (the edge), c (in the first triangle), d (in the second)
    double theta, weight;  // rest angle; 3|ē|²/(Ā1+Ā2)
  };
  static void set_flap_unfolding(RestTriangle& r, int k, const Vec3<double> x[3], const Vec3<double>& q);
  template <class S> S triangle_membrane(int t, const std::vector<S>& local) const;
  // The curved patch's tangents D[j][i] at edge midpoint j along edge direction i.
  template <class S> void curved_patch_tangents(int t, const std::vector<S>& local, Vec3<S> D[3][3]) const;
  void set_curved_rest();
  template <class S> S triangle_bending(int t, const std::vector<S>& local) const;
  template <class S> S hinge_bending(int h, const std::vector<S>& local) const;
  std::vector<int> triangle_dofs(int t) const;  // 21 slots: 3 vertices, 3 flaps, 3 edge angles
  std::vector<int> hinge_dofs(int h) const;     // 12 slots
  template <class S> S element_energy_local(int e, const std::vector<S>& local) const;
  template <class S> std::vector<S> gather(const Eigen::VectorXd& q, const std::vector<int>& dofs) const;

  TriMesh rest_;
  EdgeTopology topology_;
  Material material_;
  BendingModel bending_;
  MembraneModel membrane_;
  int num_vertices_;
  double k_membrane_, k_bending_, nu_;
  std::vector<RestTriangle> triangles_;
  std::vector<RestHinge> hinges_;
};

}  // namespace shellsound
