#!/usr/bin/python3
# Degree purity of a free sphere's modes, from its modal-model file: u_r = φ·x̂ at the vertices,
# projected on the real spherical harmonics of degree ≤ 24, orthonormalized on the vertices'
# area weights (a third of each adjacent triangle), so that the quadrature's own error does not
# count as impurity. Each mode is assigned its largest degree; per degree the table gives the
# modes, how many hold ≥ 0.99 of their ∮u_r² in it (the test's criterion), their frequencies,
# purities and the share above degree 24 (mesh-scale radial roughness). Needs h5py and scipy
# (/usr/bin/python3 on Debian: python3-h5py, python3-scipy).
#   shellsound modes sphere.obj --thickness 1e-5 --mass consistent --modes 100 -o s.modes.h5
#   /usr/bin/python3 scripts/sphere_mode_purity.py s.modes.h5
import sys

import h5py
import numpy as np
from scipy.special import sph_harm

MAX_DEGREE = 24

f = h5py.File(sys.argv[1], "r")
vertices = f["mesh/vertices"][:]
triangles = f["mesh/triangles"][:]
shapes = f["modes/shapes"][:]
frequencies = f["modes/frequencies"][:]

x = vertices - vertices.mean(0)
radial = x / np.linalg.norm(x, axis=1)[:, None]
area = 0.5 * np.linalg.norm(np.cross(vertices[triangles[:, 1]] - vertices[triangles[:, 0]],
                                     vertices[triangles[:, 2]] - vertices[triangles[:, 0]]), axis=1)
weight = np.zeros(len(vertices))
np.add.at(weight, triangles.ravel(), np.repeat(area / 3, 3))
theta = np.arccos(np.clip(radial[:, 2], -1, 1))
phi = np.arctan2(radial[:, 1], radial[:, 0])

harmonics, degree = [], []
for n in range(MAX_DEGREE + 1):
    for m in range(-n, n + 1):
        y = sph_harm(abs(m), n, phi, theta)
        harmonics.append(y.real if m == 0 else np.sqrt(2) * (y.real if m > 0 else y.imag))
        degree.append(n)
harmonics, degree = np.array(harmonics), np.array(degree)
gram = (harmonics * weight) @ harmonics.T
orthonormal = np.linalg.solve(np.linalg.cholesky(gram), harmonics)

u_r = np.einsum("mvk,vk->mv", shapes, radial)
by_degree = {}
for i, u in enumerate(u_r):
    total = np.sum(weight * u * u)
    c = (orthonormal * weight) @ u
    share = np.array([np.sum(c[degree == n] ** 2) for n in range(MAX_DEGREE + 1)]) / total
    n = int(np.argmax(share))
    by_degree.setdefault(n, []).append((frequencies[i], share[n], 1 - share.sum()))

print("| n | modes | pure (≥ 0.99) | f (Hz) | purity | above degree %d |" % MAX_DEGREE)
print("|---|---|---|---|---|---|")
for n in sorted(by_degree):
    v = by_degree[n]
    print("| %d | %d | %d | %.1f–%.1f | %.4f–%.4f | ≤ %.1e |" % (
        n, len(v), sum(1 for m in v if m[1] >= 0.99), min(m[0] for m in v), max(m[0] for m in v),
        min(m[1] for m in v), max(m[1] for m in v), max(m[2] for m in v)))
