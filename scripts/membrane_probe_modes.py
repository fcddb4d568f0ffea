#!/usr/bin/python3
# A linear membrane-only model of a thin free sphere (steel, h = 10 µm, consistent P1 mass; at
# h/R = 1e-4 the bending adds nothing measurable to modes n <= 11: on the geodesic k = 31 sphere
# this reproduces `shellsound modes` to 0.1 Hz), to try membrane strains before building them
# into modal/shell_energy: "cst" is the code's membrane linearized; "smooth-hoop" is the CST of
# the displacement's part tangent to the sphere plus the normal part's hoop strain w/R from the
# exact curvature, w linear on the triangle, integrated at the edge midpoints (a one-point w̄/R
# leaves mesh-scale radial patterns nearly free: 120 spurious modes at 6.9 kHz). Shift-invert
# eigsh near SHIFT_HZ, then the degree purity of each mode (as sphere_mode_purity.py).
#   /usr/bin/python3 scripts/membrane_probe_modes.py sphere.obj cst|smooth-hoop [SHIFT_HZ [COUNT]]
# 120 modes of a 20k-triangle sphere: 50 s on a quiet machine, up to 4 min beside other jobs.
import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from sphere_probe import (cst_strain, harmonic_basis, hoop_strain, print_purity_table, read_obj, tangent_projector,
                          vertex_weights)

E, NU, RHO, H = 2e11, 0.29, 7850.0, 1e-5
D = E * H / (1 - NU * NU) * np.array([[1, NU, 0], [NU, 1, 0], [0, 0, (1 - NU) / 2]])
# Consistent P1 mass of a triangle per unit ρ h A, for 3D displacements.
MASS = np.kron((np.ones((3, 3)) + np.eye(3)) / 12, np.eye(3))

if len(sys.argv) < 3 or sys.argv[2] not in ("cst", "smooth-hoop"):
    sys.exit("usage: membrane_probe_modes.py sphere.obj cst|smooth-hoop [SHIFT_HZ [COUNT]]")
smooth_hoop = sys.argv[2] == "smooth-hoop"
shift_hz = float(sys.argv[3]) if len(sys.argv) > 3 else 6900
count = int(sys.argv[4]) if len(sys.argv) > 4 else 120

V, T = read_obj(sys.argv[1])
V = V - V.mean(0)
R = np.linalg.norm(V, axis=1).mean()
normal = V / np.linalg.norm(V, axis=1)[:, None]
rows, cols, k_vals, m_vals = [], [], [], []
for t in T:
    B, area = cst_strain(V[t])
    if smooth_hoop:
        P = tangent_projector(normal[t])
        Ke = np.zeros((9, 9))
        for q in range(3):  # edge midpoints: exact for the quadratic integrand
            shape = np.full(3, 0.5)
            shape[q] = 0.0
            Bq = B @ P + hoop_strain(normal[t], shape, R)
            Ke += (area / 3) * Bq.T @ D @ Bq
    else:
        Ke = area * B.T @ D @ B
    dofs = np.array([[3 * v + k for k in range(3)] for v in t]).ravel()
    rows += list(np.repeat(dofs, 9))
    cols += list(np.tile(dofs, 9))
    k_vals += list(Ke.ravel())
    m_vals += list((RHO * H * area * MASS).ravel())
n3 = 3 * len(V)
K = sp.csc_matrix((k_vals, (rows, cols)), shape=(n3, n3))
M = sp.csc_matrix((m_vals, (rows, cols)), shape=(n3, n3))

t0 = time.time()
eigenvalues, vectors = sla.eigsh(K, k=count, M=M, sigma=(2 * np.pi * shift_hz) ** 2, which="LM")
f = np.sqrt(np.abs(eigenvalues)) / (2 * np.pi)
order = np.argsort(f)
f, vectors = f[order], vectors[:, order]
print("solve %.0f s, f %.1f..%.1f Hz" % (time.time() - t0, f[0], f[-1]))
weight = vertex_weights(V, T)
basis, degree = harmonic_basis(normal, weight)
radial_parts = [np.sum(vectors[:, i].reshape(-1, 3) * normal, 1) for i in range(len(f))]
print_purity_table(f, radial_parts, weight, basis, degree)
