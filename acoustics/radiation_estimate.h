#pragma once
// Each mode's sound estimated from its shape alone, without solving the exterior problem: the
// Kirchhoff approximation, calibrated against the FEM maps (docs/theory.md §11.7). It is the
// planner's estimate of which modes radiate (before any map exists) and synthesis's fallback for
// the modes a scene renders without a map.
//
// The surface pressure is taken as that of a plane wave leaving it, p = ∂p/∂n / (ik), with the
// Neumann data ∂p/∂n = ρω² u_n of docs/theory.md §0 (e^{-iωt}); the Helmholtz integral then gives
// the far field p(R d) ≈ ψ(d) e^{ikR} / R about `center`,
//   closed body:        ψ(d) = -ρω²/(4π) ∮ u_n (1 + d·n) e^{-ik d·y} dS,
//   two-sided screen:   ψ(d) = -ρω²/(4π) ∫ 2 u_n (d·n) e^{-ik d·y} dS
// (the screen's two faces: u_n(1 + d·n) on one, (-u_n)(1 - d·n) on the other). A pulsating
// sphere's power is exact at low ka and tends to the exact one at high ka. A screen's faces exchange air around its
// edges at low ka, which the approximation misses (a rigid disk: it overestimates the power by
// (3π/(4 ka))²), and that correction, with a slow drift in ka, is fitted on the default can's
// 217 FEM maps (docs/performance.md, "The fallback against the maps").
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <complex>
#include <vector>

#include "modal/modal_model.h"

namespace shellsound::acoustics {

struct RadiationEstimateOptions {
  double sound_speed = 343.0, air_density = 1.225;
  int directions = 200;  // Fibonacci directions for the radiated power (400 agree to 1e-4 at ka 12)
};

class RadiationEstimate {
 public:
  // `center`: the point the far field is expanded about (the maps' centre, so that a mode's
  // fallback and its map share their phase reference).
  RadiationEstimate(const ModalModel& model, const Eigen::Vector3d& center, const RadiationEstimateOptions& options = {});

  int num_modes() const { return int(omega_.size()); }
  bool two_sided() const { return two_sided_; }
  double radius() const { return radius_; }  // the farthest surface point from the centre, a
  // ψ(d) of mode i, calibrated (Pa·m per unit modal amplitude); `direction` need not be unit.
  std::complex<double> far_field(int mode, const Eigen::Vector3d& direction) const;
  // p(x) = ψ(d) e^{ikR}/R, R = |x - center|, d = (x - center)/R (x in the model's frame).
  std::complex<double> pressure(int mode, const Eigen::Vector3d& x) const;
  // d_rad = 2W/ω² (1/s) with W = ∮ |ψ|² dΩ / (2ρc) over options.directions directions: every mode.
  // About 1 s for 240 modes of the 20k-triangle can on two threads.
  Eigen::VectorXd radiation_dampings() const;
  // The calibration's gain on the power, in dB, at ka (1 for closed bodies).
  double calibration_db(double ka) const;

 private:
  std::complex<double> raw_far_field(int mode, const Eigen::Vector3d& unit_direction) const;

  RadiationEstimateOptions options_;
  bool two_sided_ = false;
  Eigen::Vector3d center_;
  double radius_ = 0;
  Eigen::Matrix3Xd points_;     // vertices relative to the centre
  Eigen::Matrix3Xd normals_;    // unit vertex normals (area-weighted mean of the triangles')
  Eigen::MatrixXd normal_area_;  // [modes, vertices]: u_n A, the vertex's share of ∫ u_n dS
  Eigen::VectorXd omega_;
};

}  // namespace shellsound::acoustics
