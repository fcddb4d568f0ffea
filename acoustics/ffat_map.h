#pragma once
// FFAT maps (docs/theory.md §2.1, §2.5) and the `*.ffat.h5` file (docs/file-formats.md#ffath5-ffat-maps).
//
// Angular grid of one mode: θ_i = iπ/(nθ-1), i = 0..nθ-1 (both poles included, nθ >= 2), and
// φ_l = 2πl/nφ, l = 0..nφ-1 (periodic, nφ >= 1). psi[j-1](i, l) = Ψ_j(θ_i, φ_l) so that
//   p(x) ≈ h_0(kR) Σ_{j=1}^M Ψ_j(θ,φ) (kR)^{1-j},   R = |x - center|.
#include <Eigen/Core>
#include <complex>
#include <map>
#include <string>
#include <vector>

#include "common/h5.h"

namespace shellsound::acoustics {

// How Ψ_j between the grid's nodes is read: bilinearly, or by bicubic (Catmull-Rom) convolution
// over 4 × 4 nodes, periodic in φ and continued across the poles (Ψ(−θ, φ) = Ψ(θ, φ + π), which
// needs an even nφ): its error falls like h³ against h², so a compact map holds the same
// accuracy on a grid a quarter the size (docs/theory.md §2.5).
enum class FfatInterpolation { bilinear, cubic };

struct FfatModeMap {
  double frequency_hz = 0.0;
  double wavenumber = 0.0;              // k = 2π f / c (1/m)
  std::vector<double> theta;            // nθ nodes, θ_i = iπ/(nθ-1)
  std::vector<double> phi;              // nφ nodes, φ_l = 2πl/nφ
  std::vector<Eigen::MatrixXcd> psi;    // M matrices [nθ, nφ]: psi[j-1] = Ψ_j on the grid
  std::vector<double> radii;            // sample radii of the fit, increasing, nR >= M+1
  double fit_residual = 0.0;            // FfatFit::relative_residual
  double fit_condition = 0.0;           // FfatFit::condition
  double solve_seconds = 0.0;
  long long unknowns = 0;               // size of the acoustic solve
  // Bilinear maps are stored in double precision as computed; cubic ones are the compact maps
  // of `shellsound transfer`, stored as 32-bit floats (their values in memory rounded so too).
  FfatInterpolation interpolation = FfatInterpolation::bilinear;

  int terms() const { return int(psi.size()); }
  // p at x - center (O(1)): the direction's Ψ_j by interpolation in (θ, φ), periodic in φ, then
  // p = h_0(kR) Σ_j Ψ_j (kR)^{1-j} (docs/theory.md §2.1). Valid outside the bounding sphere.
  std::complex<double> pressure(const Eigen::Vector3d& x_minus_center) const;
  // Ψ_j(θ, φ), j = 1..M (1-based, as in the formulas); θ clamped to [0, π], φ wrapped.
  std::complex<double> psi_at(int j, double theta, double phi) const;
};

// The compact form of a map (bilinear, as computed): the coarsest subgrid of every s-th node
// (s = 4, then 2) on which bicubic interpolation, with Ψ rounded to 32-bit floats, holds Ψ_1 and
// the pressure at the map's innermost radius within `tolerance` of their maxima, checked at every
// node the subgrid drops and at the given directions with their exact Ψ_1 (`exact_psi1`, e.g. a
// direct fit there). When no subgrid holds, the full grid in cubic form (never less accurate
// than the bilinear map). Returns the largest error found on the grid it keeps.
double make_compact(FfatModeMap* map, const std::vector<Eigen::Vector3d>& directions,
                    const std::vector<std::complex<double>>& exact_psi1, double tolerance);

std::vector<double> ffat_theta_grid(int ntheta);  // iπ/(nθ-1), nθ >= 2
std::vector<double> ffat_phi_grid(int nphi);      // 2πl/nφ, nφ >= 1
// Unit vectors of the grid nodes, row-major θ then φ: entry i·nφ + l is (θ_i, φ_l), so samples
// taken there reshape to the [nθ, nφ] matrices of FfatModeMap::psi.
std::vector<Eigen::Vector3d> ffat_grid_directions(int ntheta, int nphi);

struct FfatMaps {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // expansion centre x_0 (m)
  double bounding_radius = 0.0;    // the object lies in |x - center| <= bounding_radius
  double sound_speed = 343.0, air_density = 1.225;
  std::string time_convention = "exp(-i omega t)";
  std::vector<double> radiation_damping;  // d_rad,i = 2 W_i / ω_i² (1/s), one per mode
  std::vector<FfatModeMap> modes;
  // Provenance: the modal model the maps belong to, and the code that made them.
  std::string source_modes_sha256, code_version;
  std::string created_by;  // empty: "shellsound <version>"
  // Extra string attributes written at the root (e.g. "preset" = "standard"); read back as all
  // root string attributes that are not part of the schema.
  std::map<std::string, std::string> provenance;
};

// Writes the file atomically. Maps that break the schema (wrong shapes, non-finite values, radii
// inside the bounding sphere, ...) are a bug of the caller: std::logic_error, nothing written.
void write_ffat_file(const FfatMaps& maps, const std::string& path);

// Reads and checks everything; throws InputError naming the file, the field and the fix.
FfatMaps read_ffat_file(const std::string& path);

// Throws InputError when the maps belong to another modal model than the one with this hash.
void require_ffat_source(const FfatMaps& maps, const std::string& modes_sha256, const std::string& ffat_path);

// One mode's group /ffat/mode_%05d (datasets theta, phi, psi_re, psi_im [M,nθ,nφ], radii and
// attributes terms, fit_residual, fit_condition, solve_seconds, unknowns, wavenumber,
// frequency_hz). Public so that a run can keep finished modes in a sidecar file of the same
// layout. write_ffat_mode throws std::logic_error for a map that breaks the schema; read_ffat_mode
// checks the group's own consistency (not the radii against a bounding sphere; read_ffat_file
// does that) and throws InputError. A group without `frequency_hz` reads as NaN there.
void write_ffat_mode(h5::File& file, int index, const FfatModeMap& map);
FfatModeMap read_ffat_mode(const h5::File& file, int index);
std::string ffat_mode_group(int index);  // "/ffat/mode_00012"

// Bytes of Ψ data held (16 per complex value), the figure `info` and the benchmarks report.
long long ffat_bytes(const FfatMaps& maps);

// Summary lines for `shellsound info` (two-space indent, key column as the other schemas).
std::string ffat_summary(const FfatMaps& maps);

}  // namespace shellsound::acoustics
