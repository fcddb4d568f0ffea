#pragma once
// Acoustic transfer against the exact radiating spheres (docs/theory.md §1.2–§1.4, §2.3):
// pulsating (n = 0), oscillating (n = 1) and order-n spheres, each preset and mesh path.
//   shellsound validate spheres -o report/
#include <string>
#include <vector>

#include "acoustics/transfer.h"

namespace shellsound {

struct SphereTransferCase {
  int n = 0, m = 0;           // the surface displacement U·Y_n^m
  double ka = 1;
  std::string preset = "standard";
  acoustics::MeshPath path = acoustics::MeshPath::shells;
  int terms = 0;              // 0: chosen per mode; n + 2 for the extra-term check
  int surface_triangles = 5120;   // generic path: the sphere as an ordinary triangle mesh (geodesic)
};

struct SphereTransferResult {
  SphereTransferCase c;
  // max over directions |p_FFAT − p_exact| / max |p_exact| at R = innermost sample radius,
  // 3a, 5a, 10a, and the far-field pattern (Ψ1 against §2.3).
  double error_inner = 0, error_3a = 0, error_5a = 0, error_10a = 0, error_far = 0;
  double psi2_over_psi1_error = -1;  // oscillating sphere: |Ψ2/Ψ1 − i| (at the pole), else −1
  double extra_term = 0;             // contribution of the M-th term at the sample radii
  double radiation_damping_error = 0;// d_rad / exact − 1
  double fit_condition = 0, fit_residual = 0, angular_error = 0;
  int terms = 0, ntheta = 0, nphi = 0;
  long long unknowns = 0;
  double seconds = 0, factor_seconds = 0, factor_bytes = 0;
};

SphereTransferResult run_sphere_transfer_case(const SphereTransferCase& c,
                                              acoustics::LinearSolverKind solver = acoustics::LinearSolverKind::zmumps);

// The study: every case, a Markdown report, a CSV and the error-against-time data.
struct SphereStudyOptions {
  std::vector<std::string> presets{"draft", "standard", "reference"};
  std::vector<acoustics::MeshPath> paths{acoustics::MeshPath::shells, acoustics::MeshPath::generic};
  std::vector<double> ka{0.1, 0.5, 1.0, 3.141592653589793, 5.0, 10.0};
  std::vector<std::pair<int, int>> orders{{0, 0}, {1, 0}, {2, 1}, {3, 2}};
  // The generic path's sphere: 20480 triangles, because the path keeps the object's facets and a
  // coarser sphere's own shape error shows (n = 3 at ka = 1: 1.03e-2 on 5120 triangles, 3.9e-3 on
  // 20480, whose facets lie 4× closer to the sphere).
  int generic_sphere_triangles = 20480;
  // Every case fitted with M = n + 2 terms: the exact field holds n + 1, so the last term's
  // contribution at the sample radii (the table's "M-th term") measures what the fit makes of
  // the FEM's error.
  bool extra_term = false;
};
std::vector<SphereTransferResult> run_sphere_study(const SphereStudyOptions& options);
std::string sphere_study_markdown(const std::vector<SphereTransferResult>& results);
std::string sphere_study_csv(const std::vector<SphereTransferResult>& results);
// What accuracy costs: one PNG per mesh path, dir/error_vs_time_<path>.png, of each case's worst
// error (over R_inner, 3a, 5a, 10a and the far field) against its time, colour = preset,
// marker = order n, the 1 % target dashed. Returns the files written.
std::vector<std::string> write_sphere_study_plots(const std::vector<SphereTransferResult>& results,
                                                  const std::string& dir);

}  // namespace shellsound
