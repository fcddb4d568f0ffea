#pragma once
// What radiates in an acoustic transfer (transfer.h), and the shortest wavelength of a mode's
// data on its surface.
#include <Eigen/Core>

#include "meshes/tri_mesh.h"

namespace shellsound::acoustics {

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

// 2π/k_s, k_s² = ∫|∇w|² dA / ∫w² dA for w = φ·n (P1 on the triangles, area-weighted vertex
// normals): the Rayleigh quotient of the surface Laplacian, k_s² = n(n+1)/R² for a degree-n
// spherical harmonic on a sphere. Infinite when w is constant (a rigid translation's is not
// constant on a curved surface), 0 when it vanishes.
double modal_surface_wavelength(const TriMesh& mesh, const RowMatrixX3d& shape);

}  // namespace shellsound::acoustics
