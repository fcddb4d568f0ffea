#pragma once
// The options of an acoustic transfer (transfer.h): the preset, which names every parameter that
// trades accuracy for time, and the rest of what a run is given.
#include <string>
#include <vector>

#include "acoustics/analytic_radiators.h"
#include "acoustics/helmholtz_pml.h"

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
  // Consecutive bands whose highest frequencies lie within this ratio of the first's share one
  // air mesh (sized for the highest) and its analysis; each keeps its own factorization. The
  // can's meshes from 1.48 kHz up stand on its 20k modal triangles, so a mesh made for a band
  // 1.3 times higher has few more unknowns, and a mesh costs 35-60 s there. 1: a mesh per band.
  double mesh_band_ratio = 1.3;
  int band_max_iterations = 40;
  double band_tolerance = 1e-10;
  PmlProfile pml_profile = PmlProfile::bermudez;
  double angular_tolerance = 0.005;    // held-out |Ψ1| interpolation error the angular grid must meet
  int max_grid_refinements = 3;
  // The map as stored (make_compact): bicubic on the coarsest subgrid that holds Ψ1 and the
  // innermost radius's pressure within this (relative to their maxima) of the grid above and of
  // the held-out directions' direct fit, in 32-bit floats. 0: the grid above, bilinear, doubles.
  double compact_tolerance = 2e-3;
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

}  // namespace shellsound::acoustics
