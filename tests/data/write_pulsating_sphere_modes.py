#!/usr/bin/env python3
"""A modal model written the way another FE package would write one: numpy + h5py only, nothing
of shellsound, following the `*.modes.h5` schema of docs/file-formats.md#modesh5-a-modal-model
(tests/test_foreign_modal_model.cpp).

The object: a thin spherical shell, radius a = 0.1 m, as a 5120-triangle icosphere (outward
triangles), of a soft rubber-like material. Its one mode is the breathing mode, phi = U n, whose
membrane eigenvalue is exact for a thin sphere: uniform radial displacement w gives the strains
w/a, the biaxial membrane force N = E h w / ((1 - nu) a) and the radial restoring pressure 2N/a, so

    rho h w'' = -2 E h w / ((1 - nu) a^2),   lambda = omega^2 = 2 E / (rho a^2 (1 - nu)),

here ka = omega a / c = 0.99 in air (c = 343 m/s). Mass-normalized with the lumped mass
M = diag(rho h A_v) (A_v: a third of the area of the vertex's triangles), phi^T M phi =
rho h U^2 sum_v A_v = 1. /modes/residuals is left out (docs/file-formats.md#modesh5-a-modal-model
marks it optional): this script has no stiffness matrix to measure a backward error with.

usage: write_pulsating_sphere_modes.py OUT.modes.h5
"""
import sys

import h5py
import numpy as np

A, E, NU, RHO, H = 0.1, 3.5e7, 0.45, 1100.0, 2e-3


def icosphere(radius, subdivisions):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
         (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(subdivisions):
        midpoint, faces = {}, []

        def mid(i, j):
            key = (min(i, j), max(i, j))
            if key not in midpoint:
                m = verts[i] + verts[j]
                verts.append(m / np.linalg.norm(m))
                midpoint[key] = len(verts) - 1
            return midpoint[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = faces
    V, T = radius * np.array(verts), np.array(f, dtype=np.int64)
    # Outward orientation: the normal (v1 - v0) x (v2 - v0) points away from the centre.
    n = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    inward = np.einsum("ij,ij->i", n, V[T].mean(axis=1)) < 0
    T[inward] = T[inward][:, [0, 2, 1]]
    return V, T


V, T = icosphere(A, 4)
area = 0.5 * np.linalg.norm(np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]]), axis=1)
vertex_area = np.zeros(len(V))
for k in range(3):
    np.add.at(vertex_area, T[:, k], area / 3)
U = 1 / np.sqrt(RHO * H * vertex_area.sum())           # phi^T M phi = 1
Phi = (U * V / np.linalg.norm(V, axis=1)[:, None])[None]  # [r = 1, N, 3]
lam = np.array([2 * E / (RHO * A ** 2 * (1 - NU))])

with h5py.File(sys.argv[1], "w") as f:
    f.attrs.update(schema="shellsound.modes", schema_version=1,
                   created_by="tests/data/write_pulsating_sphere_modes.py (h5py)",
                   kind="shell", closed=1, rigid_modes_removed=6)
    f["/mesh/vertices"] = V                       # float64 [N,3], metres
    f["/mesh/triangles"] = T                      # int64 [T,3], 0-based, outward
    m = f.create_group("material")
    m.attrs.update(name="soft rubber", youngs_modulus=E, poisson_ratio=NU, density=RHO, thickness=H,
                   mass_damping=2.0, stiffness_damping=1e-6)
    f["/modes/eigenvalues"] = lam                 # omega^2 (rad^2/s^2)
    f["/modes/frequencies"] = np.sqrt(lam) / (2 * np.pi)
    f["/modes/shapes"] = Phi                      # [r,N,3], Phi^T M Phi = I
