#pragma once
// What the transfer*.cpp sources share and nothing else uses: a band's solve (transfer_band.cpp)
// hands each solution to the making of its map (transfer_mode_map.cpp), and sizes its mesh by
// the data's degree, estimated with the sphere quadrature of transfer_expansion.cpp.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "acoustics/acoustic_domain_mesh.h"
#include "acoustics/transfer.h"

namespace shellsound::acoustics::transfer_detail {

// The outgoing expansion's highest degree (its projection samples (n+1)(2n+2) points).
constexpr int kMaxExpansionDegree = 48;

// Degree N of the spherical-harmonic expansion of g on the sphere of radius a about center
// holding all but 1e-4 of its energy (1 % in amplitude).
int estimate_angular_degree(const NeumannData& g, const Eigen::Vector3d& center, double a);

// What a band's solve fixes for every map it makes.
struct MapSetting {
  const Radiator& radiator;
  const TransferOptions& options;
  MeshPath path;
  int degree;           // the band's angular degree: it sized the mesh and starts the angular grid
  int resolved_degree;  // the highest degree the air mesh resolves on the expansion's sphere
  const std::vector<Eigen::Vector3d>& held_out;  // directions the map's grid is checked in
};

// The map of solution `index` of the solver, at angular frequency omega, into *out (its map,
// powers, statistics and errors; not its times or factorization): sampled on shells (from the
// outgoing expansion or the FEM solution, as the preset says), fitted in FFAT terms, on an
// angular grid refined until the held-out directions agree. Writes the field to vtu_path unless
// it is empty.
void map_solution(const HelmholtzPmlSolver& solver, int index, double omega, const std::string& vtu_path,
                  const MapSetting& setting, ModeTransfer* out);

// The size a screen's surface is remeshed to for the air mesh of data up to angular frequency
// omega_top whose shortest structural wavelength is structural_wavelength (m; 0: unknown), or 0
// where the object's own triangles are kept (closed objects; screens whose target is not at
// least twice as coarse as their modal mesh; --keep-object-triangles).
double screen_surface_size(const Radiator& radiator, double omega_top, double structural_wavelength,
                           const TransferOptions& options);

// What a band's air mesh is made from, decided before it is made: by transfer_band, and by the
// cost model (transfer_cost.h) without making it.
struct AirPlan {
  MeshPath path = MeshPath::generic;
  double k_top = 0;           // the band's highest wavenumber: it sizes the mesh
  double lambda = 0;          // its wavelength
  int simplex_degree = 2;     // P_p of the tetrahedra (generic path)
  double h_simplex = 0;       // the tetrahedra's far-field size
  double h_wave = 0;          // the hex shells' radial size (shells path)
  PmlSpec pml;
  double screen_size = 0;     // a screen's remeshed surface size (m); 0: the object's triangles
};
AirPlan plan_air(const Radiator& radiator, double omega_min, double omega_max, double structural_wavelength,
                 const TransferOptions& options);
// The tetrahedral air domain of the generic path.
AcousticDomainSpec tetrahedra_spec(const Radiator& radiator, const AirPlan& plan, const TransferOptions& options);

// How run_transfer lays a modal model's modes out: degenerate multiplets (frequency groups),
// bands of groups (one factorization each) and air meshes of consecutive bands, with each mode's
// structural wavelength on the surface (screens only; 0 otherwise). Made from the whole model,
// never from the modes chosen, so that --modes and MPI ranks solve as a full run does.
struct TransferLayout {
  std::vector<std::vector<int>> groups;     // mode indices, ascending
  std::vector<std::vector<size_t>> bands;   // group indices
  std::vector<std::vector<size_t>> meshes;  // band indices
  std::vector<double> structural_wavelength;  // per mode (m)
  double band_structural_wavelength(size_t band) const;  // the band's shortest
};
TransferLayout transfer_layout(const ModalModel& model, const Radiator& radiator, const TransferOptions& options);

}  // namespace shellsound::acoustics::transfer_detail
