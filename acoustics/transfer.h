#pragma once
// Acoustic transfer of a modal model: for every mode, the exterior radiation problem with
// Neumann data ρω²(φ·n) at unit modal amplitude, solved by FEM + PML (helmholtz_pml.h), sampled
// on concentric spheres, fitted by an M-term FFAT expansion (ffat_fit.h) and stored as maps
// (ffat_map.h), plus the radiation damping d_rad = 2W/ω² (docs/theory.md §11.1).
//
//   shellsound transfer obj.modes.h5 -o obj.ffat.h5 [--preset draft|standard|reference]
//                      [--mesh-path auto|generic|shells] [--solver zmumps|umfpack] [--vtu DIR]
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "acoustics/analytic_radiators.h"
#include "acoustics/ffat_map.h"
#include "acoustics/helmholtz_pml.h"
#include "meshes/tri_mesh.h"
#include "modal/modal_model.h"

namespace shellsound::acoustics {

// Every parameter that trades accuracy for time, named (docs/performance.md, "Accuracy costs time: presets").
// Radii are in units of the object's bounding radius a.
struct TransferPreset {
  std::string name;
  int fe_degree = 2;                   // Q_p hexes (shells path) / P_p tetrahedra (generic path)
  double points_per_wavelength = 12;   // nodes per wavelength, radially (and in the generic mesh)
  double max_layer_ratio = 0.15;       // near field: layer thickness ≤ this × r (fields vary like r^{-n-1})
  double angular_points_per_order = 12;// nodes per angular wavelength 2π/N of the Neumann data's degree N
  int min_cells_per_cube_edge = 4;
  // How the shells' pressure is obtained:
  //   "multipole": the FEM solution on one sphere R_s = projection_radius·a is expanded in outgoing
  //     spherical waves, p = Σ c_nm h_n(kR) Y_nm (exact outside the sources' sphere, §2.2), which
  //     gives the pressure on shells at any radius; the FEM domain ends just beyond R_s.
  //   "fem": every shell is sampled from the FEM solution, so the domain reaches sample_outer.
  std::string sampling = "multipole";
  double projection_radius = 1.25;     // R_s (× a), multipole sampling
  double expansion_floor = 1e-3;       // waves below this × the largest at R_s are FEM error: dropped
  double sample_inner = 1.25, sample_outer = 6.0;  // FFAT sample radii span (× a), geometric
  int sample_radii = 6;                // nR ≥ M+1
  int max_terms = 5;                   // M ≤ min(max_terms, nR − 1), chosen per mode by the fit residual
  double fit_tolerance = 1e-3;         // accept the smallest M whose relative fit residual is below this
  double pml_gap = 0.05;               // PML starts at sample_outer·(1 + gap)
  double pml_thickness = 0.5;          // × a
  int pml_layers = 8;                  // geometric, ×1.5 away from R_pml (shells path)
  int generic_pml_layers = 3;          // uniform element layers across the PML (generic path)
  // Open screens (generic path): the surface's elements at the free edges, relative to the
  // surface size (the edge's r^-1/2 singularity; the oscillating disk's far field is 1.8 %, 1.0 %,
  // 0.6 % low at 1/4, 1/8, 1/16: docs/validation.md, "Open shells: the oscillating disk").
  double free_edge_ratio = 0.125;
  double generic_pml_wavelengths = 0.25;  // generic path: PML at least this many wavelengths thick
  // Generic path: and at most this many (0: no cap), where pml_thickness·a is thicker. At high ka
  // 0.5a is many wavelengths of tetrahedra that absorb nothing more (0.93 λ at 5 kHz on the can).
  double generic_pml_max_wavelengths = 0.5;
  // Frequency bands (run_transfer): modes within (1 + band_width) of a band's lowest frequency
  // share one air mesh (sized for the band's highest) and one factorization; the band's other
  // frequencies are solved by GMRES preconditioned with it, to band_tolerance in the relative
  // residual, or factorized themselves when band_max_iterations are not enough. 0: one mesh per
  // frequency (the modes of a degenerate multiplet always share theirs).
  double band_width = 0.05;
  int band_max_iterations = 40;
  double band_tolerance = 1e-10;
  PmlProfile pml_profile = PmlProfile::bermudez;
  double angular_tolerance = 0.005;    // held-out |Ψ1| interpolation error the angular grid must meet
  int max_grid_refinements = 3;
  // The benchmark's naive baseline (issue 3, "Performance"): radial layers all p·λ/ppw thick from
  // the body to R_pml (no ratio·r near-field grading) and the pml_layers equally spaced across the
  // PML (no ×1.5 growth). Shells path only.
  bool uniform_layers = false;
};
// "draft", "standard", "reference" (multipole sampling), "standard-direct" (the standard
// discretization with every shell sampled from a larger FEM domain) or "naive" (the benchmark's
// baseline: standard's sample shells to 6a all sampled from the FEM domain, uniform layers);
// InputError otherwise.
TransferPreset transfer_preset(const std::string& name);

enum class MeshPath { automatic, generic, shells };
MeshPath parse_mesh_path(const std::string& name);
const char* to_string(MeshPath path);

struct TransferOptions {
  TransferPreset preset = transfer_preset("standard");
  MeshPath mesh_path = MeshPath::automatic;
  LinearSolverKind solver = LinearSolverKind::zmumps;
  Medium medium;
  std::string vtu_dir;         // empty: none
  std::vector<int> vtu_modes;  // modes to write (empty with vtu_dir: all)
  unsigned seed = 12345;       // held-out directions
  int terms = 0;               // FFAT terms M: 0 chooses per mode by the fit residual
  // Open shells radiate from both faces: as a two-sided screen (the default; validated on the
  // oscillating disk, docs/validation.md, "Open shells: the oscillating disk"), or through the
  // thickened surrogate (open_shell_surrogate.h).
  bool open_shell_surrogate = false;
  bool keep_object_triangles = false;  // screens: never remesh the surface (see transfer_modes)
  double surrogate_thickness = 0;  // the surrogate's thickness (m); 0: 2 % of the bounding radius
  int stop_after = 0;          // stop (output not written, sidecar kept) after this many new solves; 0: never
  // Solve only the frequency groups holding these modes (empty: all). The output is written only
  // once every mode is in the sidecar; otherwise the run ends with the sidecar kept.
  std::vector<int> only_modes;
};

// What radiates: a closed surface about `center`, with bounding radius `bounding_radius`.
struct Radiator {
  TriMesh surface;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double bounding_radius = 0;
  // Shells path: the surface is a sphere of this radius about center (0: not sphere-like).
  double sphere_radius = 0;
  // An open surface (free edges): the generic path meshes it as a two-sided screen
  // (acoustic_domain_mesh.h), whose two faces see ∂p/∂n_body = g(x, ±n).
  bool open_screen = false;
};
// Bounding sphere (box centre, farthest vertex), sphere-likeness (closed, all vertices within
// 0.5 % of their mean radius), open_screen (the surface has free edges).
Radiator make_radiator(const TriMesh& surface);

// The outgoing spherical-wave expansion of a solved field beyond a sphere R_s (see transfer.cpp).
class OutgoingExpansion {
 public:
  // Expands solution `index` of the solver in degrees ≤ n_max and keeps those ≤ resolved_degree,
  // the finest the FEM mesh represents on the sphere: above it, what the projection finds is the
  // mesh's own error (waves at its element scale), however large.
  OutgoingExpansion(const HelmholtzPmlSolver& solver, int index, const Eigen::Vector3d& center, double radius,
                    double k, int n_max, double noise_floor, int resolved_degree);
  // p at center + R_i d, [nR, D].
  Eigen::MatrixXcd pressure(const std::vector<double>& radii, const std::vector<Eigen::Vector3d>& directions) const;
  // The same on the tensor grid θ_t × φ_f, columns θ-major (as ffat_grid_directions), by
  // separation of variables.
  Eigen::MatrixXcd pressure_on_grid(const std::vector<double>& radii, const std::vector<double>& theta,
                                    const std::vector<double>& phi) const;
  // sqrt of the energy share of the two highest degrees at R_s: the truncation's size.
  double tail_fraction() const { return tail_; }
  // The highest degree n kept above the noise floor (−1: none): an M-term FFAT expansion holds
  // the expanded field exactly when M ≥ n + 1 (h_n(x) = h_0(x) Σ_{j≤n} b_nj x^{−j}).
  int highest_degree() const;
  // sqrt of the share of degrees ≥ n in ∮|p|² over the sphere of radius R (outside R_s).
  double share_from_degree(int n, double radius) const;
  int max_degree() const { return n_max_; }
  // Power radiated to infinity (W): the far-field flux Σ |c_nm|² / (2ρck²).
  double radiated_power(double air_density, double sound_speed) const;

 private:
  Eigen::MatrixXcd radial_coefficients(const std::vector<double>& radii) const;

  Eigen::Vector3d center_;
  double radius_, k_;
  int n_max_;
  Eigen::VectorXcd coefficients_;  // c_nm, (n, m) in the order n = 0.., m = −n..n
  double tail_ = 0;
};

struct ModeTransfer {
  FfatModeMap map;
  double radiated_power = 0;  // W at the given Neumann data (watts): far-field flux (multipole) or surface
  double surface_power = 0;   // ½ Re ∮ p v̄_n dS on the body, for comparison
  HelmholtzStats stats;
  double angular_error = 0;   // held-out |Ψ1| interpolation error of the chosen grid
  double extra_term = 0;      // contribution of the M-th term at the sample radii (relative)
  int angular_degree = 0;     // the Neumann data's estimated spherical-harmonic degree
  double expansion_tail = 0;  // multipole sampling: OutgoingExpansion::tail_fraction
  MeshPath path = MeshPath::shells;
  double seconds = 0;
  double factored_at_hz = 0;  // the frequency of the factorization its solve used (GMRES: another)
};

// One mode (or one Neumann datum) at angular frequency omega. `angular_degree` < 0: estimated
// from the Neumann data (shells path) or from ka (generic path).
ModeTransfer transfer_one(const Radiator& radiator, double omega, const NeumannData& g, const TransferOptions& options,
                          int angular_degree = -1, const std::string& vtu_path = "");
// Several Neumann data at one frequency (a degenerate multiplet): one mesh, one factorization,
// one map each.
// `structural_wavelength` (m, 0: unknown): the shortest wavelength of the data's variation on the
// surface (modal_surface_wavelength). With it, an open screen's air mesh stands on a remeshed
// copy of the surface at min(max_layer_ratio·a, structural_wavelength/8, the acoustic size),
// graded to preset.free_edge_ratio of that at the free edges, instead of on the modal mesh's
// triangles, when that is at least twice as coarse: the Neumann data is interpolated from the
// modal mesh at the faces' quadrature points either way. Infinite: the data does not vary.
std::vector<ModeTransfer> transfer_modes(const Radiator& radiator, double omega, const std::vector<NeumannData>& data,
                                         const TransferOptions& options, int angular_degree = -1,
                                         const std::vector<std::string>& vtu_paths = {},
                                         double structural_wavelength = 0);

// The modes of one frequency band: one air mesh, sized for the band's highest frequency and
// every datum's degree (and, on screens, the shortest structural_wavelength, as in
// transfer_modes); one factorization at the frequency nearest the band's geometric middle; each
// other frequency solved by GMRES preconditioned with it (HelmholtzPmlSolver::solve_near), or
// factorized itself when GMRES does not converge. Data at one frequency (a degenerate
// multiplet) share a solve. Data with solve[i] false are not solved but still size the mesh
// and place the factorization, so that a band resumed with some modes done is solved exactly as
// the whole band was. on_done(i, result) is called as each datum's map is finished.
struct TransferBand {
  std::vector<double> omegas;        // per datum (rad/s)
  std::vector<NeumannData> data;
  std::vector<char> solve;           // per datum; empty: all
  std::vector<std::string> vtu_paths;
  double structural_wavelength = 0;  // m; 0: unknown
};
std::vector<ModeTransfer> transfer_band(const Radiator& radiator, const TransferBand& band,
                                        const TransferOptions& options, int angular_degree = -1,
                                        const std::function<void(size_t, const ModeTransfer&)>& on_done = {});

// 2π/k_s, k_s² = ∫|∇w|² dA / ∫w² dA for w = φ·n (P1 on the triangles, area-weighted vertex
// normals): the Rayleigh quotient of the surface Laplacian, k_s² = n(n+1)/R² for a degree-n
// spherical harmonic on a sphere. Infinite when w is constant (a rigid translation's is not
// constant on a curved surface), 0 when it vanishes.
double modal_surface_wavelength(const TriMesh& mesh, const RowMatrixX3d& shape);

// The whole command: modes spread over MPI ranks, finished modes kept in `out_path.partial/`
// and reused by a rerun with the same arguments, the output written atomically by rank 0.
// The open-shell surrogate's error: mode `mode` transferred with the surrogate thickness t0,
// t0/2, t0/4, ... until |p| on a sphere of radius 3a (200 fixed directions) changes by less than
// `tolerance` (relative to its maximum), at most `max_halvings` times.
struct SurrogateStep {
  double thickness = 0;
  double change = -1;  // max | |p_t| − |p_{2t}| | / max |p_t|; −1 for the first
  long long unknowns = 0;
  double seconds = 0;
};
std::vector<SurrogateStep> surrogate_thickness_study(const ModalModel& model, int mode, const TransferOptions& options,
                                                     double t0, double tolerance = 5e-3, int max_halvings = 4);

struct TransferReport {
  int reused = 0, solved = 0;  // on this rank
  bool complete = false;       // the output file was written
};
void run_transfer(const std::string& modes_path, const std::string& out_path, const TransferOptions& options,
                  TransferReport* report = nullptr);

}  // namespace shellsound::acoustics
