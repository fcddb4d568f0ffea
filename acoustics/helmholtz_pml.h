#pragma once
// The exterior radiation problem of one mode, solved with finite elements and a radial PML
// (docs/theory.md §3): deal.II lives in helmholtz_pml_dealii.cpp only; this header speaks Eigen.
//
//   find p with  ∫ (A ∇p)·∇v − k² J p v dV = ∮_body ∂p/∂n_out v dS   for all v        (§3.2)
//   A = (s̄²/d) P_r + d (I − P_r),  J = d s̄²,  d = 1 + iσ/ω,  s̄ = r̃/r,  r̃ = r + (i/ω)∫σ   (§3.1)
//
// with e^{-iωt}, outgoing e^{+ikr}/r; ∂p/∂n_out = −∂p/∂n_body = −ρω²(φ·n) on the body, and
// homogeneous Neumann on the PML's outer sphere (the PML has absorbed the wave by then).
// The matrix is complex symmetric (the form is bilinear): ZMUMPS LDL^T or UMFPACK LU.
#include <Eigen/Core>
#include <complex>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "acoustics/complex_symmetric_solver.h"

namespace shellsound::acoustics {

struct TetDomainMesh;

enum class PmlProfile {
  bermudez,    // σ = c / (R_ext − r): unbounded, parameter-free (§3.3)
  polynomial,  // σ = σ_max ((r − R_0)/L)^p, σ_max from the continuum reflection R_th (§3.3)
};
const char* to_string(PmlProfile profile);

struct PmlSpec {
  double inner_radius = 0;  // R_0: the PML starts here (about the domain centre)
  double outer_radius = 0;  // R_ext
  PmlProfile profile = PmlProfile::bermudez;
  int polynomial_degree = 2;
  double reflection = 1e-5;  // R_th, polynomial profile only
};

// The shells path: curved concentric hexahedral shells around a sphere of radius body_radius.
// Each layer is a cube-sphere of 6 s² cells (s = cells_per_cube_edge), equiangular.
struct ShellsMeshSpec {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double body_radius = 0;
  std::vector<double> layer_radii;  // increasing, from body_radius to pml.outer_radius inclusive
  int cells_per_cube_edge = 4;
  int fe_degree = 2;                // Q_p elements with a degree-p mapping onto the spheres
  PmlSpec pml;
};

// ∂p/∂n_body (Pa/m) at a point x of the body's surface with unit outward body normal n.
using NeumannData = std::function<std::complex<double>(const Eigen::Vector3d& x, const Eigen::Vector3d& n)>;

struct HelmholtzStats {
  long long unknowns = 0;
  long long cells = 0;
  double setup_seconds = 0, assemble_seconds = 0, factor_seconds = 0, solve_seconds = 0;
  double factor_bytes = 0;          // measured (ZMUMPS) or estimated (UMFPACK)
  double max_relative_residual = 0; // ||A x − b|| / ||b|| over the last solve's right-hand sides
  int iterations = 0;                // GMRES iterations of the last solve_near (worst datum); 0: direct
};

class HelmholtzPmlSolver {
 public:
  // Builds the mesh and the degrees of freedom; nothing frequency-dependent yet.
  static std::unique_ptr<HelmholtzPmlSolver> on_concentric_shells(const ShellsMeshSpec& spec,
                                                                  LinearSolverKind solver);
  // The generic path: a tetrahedral air domain from acoustic_domain_mesh.h (boundary tag 1 =
  // body, 2 = outer sphere), P_p simplex elements (flat faces: deal.II 9.4 has no curved simplices).
  static std::unique_ptr<HelmholtzPmlSolver> on_tetrahedra(const TetDomainMesh& mesh, const Eigen::Vector3d& center,
                                                           const PmlSpec& pml, int fe_degree, LinearSolverKind solver);
  virtual ~HelmholtzPmlSolver() = default;

  virtual long long unknowns() const = 0;
  // Estimated bytes of the factorization (MUMPS's analysis estimate, or a fill model for
  // UMFPACK); the symbolic analysis is done here once and reused by factorize().
  virtual double estimate_factor_bytes() = 0;
  // Assembles the matrix at wavenumber k (sound speed c) and factorizes it.
  virtual void factorize(double k, double sound_speed) = 0;
  // Solves for several Neumann data with the current factorization (degenerate modes share
  // it); solutions are kept, indexed 0..data.size()-1, until the next call. Throws
  // NumericalError when a residual exceeds tolerance or a value is not finite.
  virtual void solve(const std::vector<NeumannData>& data) = 0;
  // Solves datum i at its own wavenumber ks[i] with the current factorization, made at a nearby
  // wavenumber k0, as the preconditioner: GMRES on A(k_i) A(k0)⁻¹ for every datum in lockstep,
  // so that each iteration applies the factors to all the data's vectors in one
  // multi-right-hand-side solve (8 at once cost 1.7 single solves on the can's 439k unknowns),
  // until ||A(k_i) x − b|| ≤ tolerance ||b||. A(k_i) is never assembled: it is applied as
  // K v − k² M v + P(k) v, the PML cells' part P(k) held on the entries they touch. The
  // preconditioned operator is I − A(k0)⁻¹ (A(k0) − A(k)), close to I for |k − k0| ≪ k away
  // from resonances. Returns each datum's iterations, or −1 where max_iterations were not enough
  // (that datum keeps no solution: the caller factorizes at its k); the solutions are indexed
  // 0..data.size()-1 until the next solve. Throws NumericalError on non-finite values.
  virtual std::vector<int> solve_near(const std::vector<double>& ks, const std::vector<NeumannData>& data,
                                      double tolerance, int max_iterations) = 0;
  // Bytes solve_near holds per datum beyond the factors, at most (its Krylov basis and P(k)).
  virtual double solve_near_bytes_per_datum(int max_iterations) const = 0;
  // Complex pressure of solution `index` at points inside the physical region.
  virtual std::vector<std::complex<double>> pressure(int index, const std::vector<Eigen::Vector3d>& points) const = 0;
  // W = ½ Re ∮ p v̄_n dS with v_n = −iω u_n = −i (∂p/∂n_body)/(ρω): the power solution `index` radiates.
  virtual double radiated_power(int index, double omega, double air_density) const = 0;
  // |p|, Re p, Im p of solution `index` for ParaView.
  virtual void write_vtu(int index, const std::string& path) const = 0;
  virtual const HelmholtzStats& stats() const = 0;
};

}  // namespace shellsound::acoustics
