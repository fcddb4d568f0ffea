#!/usr/bin/python3
# Does a sphere mesh's CST membrane couple a smooth radial field to mesh-scale radial patterns?
# Builds the linear CST membrane stiffness K (plane stress, steel's E and ν; thickness cancels)
# on an OBJ sphere mesh, applies u = Y_8^0(x̂) x̂ (pure radial, degree 8), and prints the share of
# the radial force's ∮f_r² above degree 24 (area-weighted projection, as sphere_mode_purity.py).
# With --smooth-hoop the strain is the CST's of the tangential part of u plus the normal part's
# hoop strain w̄/R (one point: the vertices' mean) from the smooth curvature (a linear probe of a
# possible membrane, not the code's).
#   /usr/bin/python3 scripts/membrane_hoop_forcing.py [--smooth-hoop] sphere.obj ...
import sys

import numpy as np
import scipy.sparse as sp
from scipy.special import sph_harm

from sphere_probe import (cst_strain, degree_shares, harmonic_basis, hoop_strain, read_obj, tangent_projector,
                          vertex_weights)

E, NU = 2e11, 0.29
smooth_hoop = "--smooth-hoop" in sys.argv
D = E / (1 - NU * NU) * np.array([[1, NU, 0], [NU, 1, 0], [0, 0, (1 - NU) / 2]])

for path in [a for a in sys.argv[1:] if not a.startswith("--")]:
    V, T = read_obj(path)
    V = V - V.mean(0)
    R = np.linalg.norm(V, axis=1).mean()
    normal = V / np.linalg.norm(V, axis=1)[:, None]
    rows, cols, vals = [], [], []
    for t in T:
        B, area = cst_strain(V[t])
        if smooth_hoop:
            B = B @ tangent_projector(normal[t]) + hoop_strain(normal[t], np.full(3, 1 / 3), R)
        dofs = np.array([[3 * v + k for k in range(3)] for v in t]).ravel()
        rows += list(np.repeat(dofs, 9))
        cols += list(np.tile(dofs, 9))
        vals += list((area * B.T @ D @ B).ravel())
    K = sp.csr_matrix((vals, (rows, cols)), shape=(3 * len(V), 3 * len(V)))
    weight = vertex_weights(V, T)
    basis, degree = harmonic_basis(normal, weight)
    theta = np.arccos(np.clip(normal[:, 2], -1, 1))
    w = sph_harm(0, 8, np.arctan2(normal[:, 1], normal[:, 0]), theta).real
    f = (K @ (w[:, None] * normal).ravel()).reshape(-1, 3)
    f_r = np.sum(f * normal, 1) / weight  # force per area
    print("%s%s: f_r above degree %d: %.2e" % (path, " (smooth hoop)" if smooth_hoop else "", degree.max(),
                                              1 - degree_shares(f_r, weight, basis, degree).sum()))
