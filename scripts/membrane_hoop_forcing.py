#!/usr/bin/python3
# Does a sphere mesh's CST membrane couple a smooth radial field to mesh-scale radial patterns?
# Builds the linear CST membrane stiffness K (plane stress, steel's E and ν; thickness cancels)
# on an OBJ sphere mesh, applies u = Y_8^0(x̂) x̂ (pure radial, degree 8), and prints the share of
# the radial force's ∮f_r² above degree 24 (area-weighted projection, as sphere_mode_purity.py).
# With --smooth-hoop the strain is the CST's of the tangential part of u plus the normal part's
# hoop strain w̄/R from the smooth curvature (a linear probe of a possible membrane, not the code's).
#   /usr/bin/python3 scripts/membrane_hoop_forcing.py [--smooth-hoop] sphere.obj ...
import sys

import numpy as np
import scipy.sparse as sp
from scipy.special import sph_harm

MAX_DEGREE, E, NU = 24, 2e11, 0.29
smooth_hoop = "--smooth-hoop" in sys.argv
D = E / (1 - NU * NU) * np.array([[1, NU, 0], [NU, 1, 0], [0, 0, (1 - NU) / 2]])


def read_obj(path):
    v, t = [], []
    for line in open(path):
        s = line.split()
        if s and s[0] == "v":
            v.append([float(x) for x in s[1:4]])
        elif s and s[0] == "f":
            t.append([int(x.split("/")[0]) - 1 for x in s[1:4]])
    return np.array(v), np.array(t)


for path in [a for a in sys.argv[1:] if not a.startswith("--")]:
    V, T = read_obj(path)
    V = V - V.mean(0)
    R = np.linalg.norm(V, axis=1).mean()
    normal = V / np.linalg.norm(V, axis=1)[:, None]
    rows, cols, vals = [], [], []
    weight = np.zeros(len(V))
    for t in T:
        X = V[t]
        e1, e2 = X[1] - X[0], X[2] - X[0]
        n = np.cross(e1, e2)
        area = 0.5 * np.linalg.norm(n)
        n /= 2 * area
        a1 = e1 / np.linalg.norm(e1)
        a2 = np.cross(n, a1)
        xy = np.array([[(X[i] - X[0]) @ a1, (X[i] - X[0]) @ a2] for i in range(3)])
        b = np.array([xy[1, 1] - xy[2, 1], xy[2, 1] - xy[0, 1], xy[0, 1] - xy[1, 1]]) / (2 * area)
        c = np.array([xy[2, 0] - xy[1, 0], xy[0, 0] - xy[2, 0], xy[1, 0] - xy[0, 0]]) / (2 * area)
        B = np.zeros((3, 9))  # strain (ε11, ε22, γ12) from the three vertices' 3D displacements
        for i in range(3):
            B[0, 3 * i:3 * i + 3] = b[i] * a1
            B[1, 3 * i:3 * i + 3] = c[i] * a2
            B[2, 3 * i:3 * i + 3] = c[i] * a1 + b[i] * a2
        if smooth_hoop:
            P, H = np.zeros((9, 9)), np.zeros((3, 9))
            for i in range(3):
                nv = normal[t[i]]
                P[3 * i:3 * i + 3, 3 * i:3 * i + 3] = np.eye(3) - np.outer(nv, nv)
                H[0, 3 * i:3 * i + 3] = H[1, 3 * i:3 * i + 3] = nv / (3 * R)
            B = B @ P + H
        dofs = np.array([[3 * v + k for k in range(3)] for v in t]).ravel()
        rows += list(np.repeat(dofs, 9))
        cols += list(np.tile(dofs, 9))
        vals += list((area * B.T @ D @ B).ravel())
        weight[t] += area / 3
    K = sp.csr_matrix((vals, (rows, cols)), shape=(3 * len(V), 3 * len(V)))
    theta = np.arccos(np.clip(normal[:, 2], -1, 1))
    phi = np.arctan2(normal[:, 1], normal[:, 0])
    Y = []
    for n in range(MAX_DEGREE + 1):
        for m in range(-n, n + 1):
            y = sph_harm(abs(m), n, phi, theta)
            Y.append(y.real if m == 0 else np.sqrt(2) * (y.real if m > 0 else y.imag))
    Y = np.array(Y)
    Q = np.linalg.solve(np.linalg.cholesky((Y * weight) @ Y.T), Y)
    w = sph_harm(0, 8, phi, theta).real
    f = (K @ (w[:, None] * normal).ravel()).reshape(-1, 3)
    f_r = np.sum(f * normal, 1) / weight  # force per area
    c = (Q * weight) @ f_r
    print("%s%s: f_r above degree %d: %.2e" % (path, " (smooth hoop)" if smooth_hoop else "", MAX_DEGREE,
                                              1 - np.sum(c ** 2) / np.sum(weight * f_r * f_r)))
