#pragma once
// Acoustic transfer of a modal model: for every mode, the exterior radiation problem with
// Neumann data ρω²(φ·n) at unit modal amplitude, solved by FEM + PML (helmholtz_pml.h), sampled
// on concentric spheres, fitted by an M-term FFAT expansion (ffat_fit.h) and stored as maps
// (ffat_map.h), plus the radiation damping d_rad = 2W/ω² (docs/theory.md §11.1).
//
//   shellsound transfer obj.modes.h5 -o obj.ffat.h5 [--preset draft|standard|reference]
//                      [--mesh-path auto|generic|shells] [--solver zmumps|umfpack] [--vtu DIR]
//
// The pieces: transfer_options.h (presets and options), transfer_radiator.h (what radiates),
// transfer_expansion.h (the outgoing expansion); a band's solve, one mode's map, the driver and
// the surrogate study are transfer_band.cpp, transfer_mode_map.cpp, transfer_run.cpp and
// transfer_surrogate_study.cpp.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "acoustics/ffat_map.h"
#include "acoustics/helmholtz_pml.h"
#include "acoustics/transfer_expansion.h"
#include "acoustics/transfer_options.h"
#include "acoustics/transfer_radiator.h"
#include "meshes/tri_mesh.h"
#include "modal/modal_model.h"

namespace shellsound::acoustics {

struct ModeTransfer {
  FfatModeMap map;
  double radiated_power = 0;  // W at the given Neumann data (watts): far-field flux (multipole) or surface
  double surface_power = 0;   // ½ Re ∮ p v̄_n dS on the body, for comparison
  HelmholtzStats stats;
  double angular_error = 0;   // held-out |Ψ1| interpolation error of the chosen grid
  double compact_error = 0;   // the compact map's largest error against that grid (make_compact)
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
// transfer_modes), and its analysis. The band holds one or more factorization bands
// (factor_band): each is factorized once, at the frequency nearest its geometric middle, and its
// other frequencies are solved by GMRES preconditioned with that factorization, in lockstep
// (HelmholtzPmlSolver::solve_near), or factorized themselves where GMRES does not converge.
// Data at one frequency (a degenerate multiplet) share a solve. Data with solve[i] false are not
// solved but still size the mesh and place the factorizations, so that a band resumed with some
// modes done, or solved for some modes only (--modes), is solved exactly as the whole band was.
// on_done(i, result) is called as each datum's map is finished.
struct TransferBand {
  std::vector<double> omegas;        // per datum (rad/s)
  std::vector<NeumannData> data;
  std::vector<char> solve;           // per datum; empty: all
  std::vector<int> factor_band;      // per datum, ascending with frequency; empty: one factorization band
  std::vector<std::string> vtu_paths;
  double structural_wavelength = 0;  // m; 0: unknown
};
std::vector<ModeTransfer> transfer_band(const Radiator& radiator, const TransferBand& band,
                                        const TransferOptions& options, int angular_degree = -1,
                                        const std::function<void(size_t, const ModeTransfer&)>& on_done = {});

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

// The whole command: modes spread over MPI ranks, finished modes kept in `out_path.partial/`
// and reused by a rerun with the same arguments, the output written atomically by rank 0.
struct TransferReport {
  int reused = 0, solved = 0;  // on this rank
  bool complete = false;       // the output file was written
};
void run_transfer(const std::string& modes_path, const std::string& out_path, const TransferOptions& options,
                  TransferReport* report = nullptr);

}  // namespace shellsound::acoustics
