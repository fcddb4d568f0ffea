#pragma once
// The mid-edge shell's director (docs/theory.md §5.2), shared by the shell energy
// (modal/shell_energy.cpp) and the reduced element kernels (synthesis/nonlinear/element_kernel.cpp), for
// doubles and dual numbers alike.
#include "modal/dual.h"

namespace shellsound {

// Mid-edge director of edge k of triangle x (joining x_{k+1} -> x_{k+2}): the mean of this
// face's normal and the flap face's (or this face's alone on a boundary), rotated about the
// edge by φ. `sign` orients the rotation axis along the global edge direction so that both
// triangles see the same director.
template <class S>
Vec3<S> midedge_director(const Vec3<S> x[3], const Vec3<S>& n, int k, const Vec3<S>* flap, const S& phi,
                         double sign, double rest_offset = 0.0) {
  const Vec3<S>& a = x[(k + 1) % 3];
  const Vec3<S>& b = x[(k + 2) % 3];
  Vec3<S> m = n;
  if (flap) {
    const Vec3<S> n_flap = normalized(cross(a - b, *flap - b));
    m = normalized(n + n_flap);
  }
  const Vec3<S> t = normalized(b - a) * sign;
  const S angle = phi + rest_offset;
  return m * cos_ad(angle) + cross(t, m) * sin_ad(angle);
}

}  // namespace shellsound
