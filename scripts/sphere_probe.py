# Shared pieces of the thin-sphere probes (sphere_mode_purity.py, membrane_hoop_forcing.py,
# membrane_probe_modes.py): OBJ reading, vertex area weights, the real spherical harmonics
# orthonormalized on those weights, the degree-purity table, and the CST membrane's strain
# matrix with its smooth-hoop variant's pieces. /usr/bin/python3 (numpy, scipy).
import numpy as np
from scipy.special import sph_harm

MAX_DEGREE = 24


def read_obj(path):
    v, t = [], []
    for line in open(path):
        s = line.split()
        if s and s[0] == "v":
            v.append([float(x) for x in s[1:4]])
        elif s and s[0] == "f":
            t.append([int(x.split("/")[0]) - 1 for x in s[1:4]])
    return np.array(v), np.array(t)


def vertex_weights(vertices, triangles):
    """A third of each adjacent triangle's area per vertex."""
    area = 0.5 * np.linalg.norm(np.cross(vertices[triangles[:, 1]] - vertices[triangles[:, 0]],
                                         vertices[triangles[:, 2]] - vertices[triangles[:, 0]]), axis=1)
    weight = np.zeros(len(vertices))
    np.add.at(weight, triangles.ravel(), np.repeat(area / 3, 3))
    return weight


def harmonic_basis(radial, weight, max_degree=MAX_DEGREE):
    """Real harmonics of degree <= max_degree at the directions `radial`, orthonormalized on the
    weights (so that the quadrature's own error does not count as impurity), and their degrees."""
    theta = np.arccos(np.clip(radial[:, 2], -1, 1))
    phi = np.arctan2(radial[:, 1], radial[:, 0])
    harmonics, degree = [], []
    for n in range(max_degree + 1):
        for m in range(-n, n + 1):
            y = sph_harm(abs(m), n, phi, theta)
            harmonics.append(y.real if m == 0 else np.sqrt(2) * (y.real if m > 0 else y.imag))
            degree.append(n)
    harmonics = np.array(harmonics)
    gram = (harmonics * weight) @ harmonics.T
    return np.linalg.solve(np.linalg.cholesky(gram), harmonics), np.array(degree)


def degree_shares(u, weight, basis, degree):
    """Share of ∮u² in each degree <= max_degree (what is missing is above it)."""
    c = (basis * weight) @ u
    return np.array([np.sum(c[degree == n] ** 2) for n in range(degree.max() + 1)]) / np.sum(weight * u * u)


def print_purity_table(frequencies, radial_parts, weight, basis, degree):
    """Each mode assigned its largest degree; per degree: modes, how many hold >= 0.99 of ∮u_r²
    in it (the test's criterion), frequencies, purities, and the share above the basis."""
    by_degree = {}
    for f, u in zip(frequencies, radial_parts):
        share = degree_shares(u, weight, basis, degree)
        n = int(np.argmax(share))
        by_degree.setdefault(n, []).append((f, share[n], 1 - share.sum()))
    print("| n | modes | pure (≥ 0.99) | f (Hz) | purity | above degree %d |" % degree.max())
    print("|---|---|---|---|---|---|")
    for n in sorted(by_degree):
        v = by_degree[n]
        print("| %d | %d | %d | %.1f–%.1f | %.4f–%.4f | ≤ %.1e |" % (
            n, len(v), sum(1 for m in v if m[1] >= 0.99), min(m[0] for m in v), max(m[0] for m in v),
            min(m[1] for m in v), max(m[1] for m in v), max(m[2] for m in v)))


def cst_strain(X):
    """The CST's constant strain (ε11, ε22, γ12) in the facet's frame from its three vertices' 3D
    displacements, [3, 9], and the facet's area."""
    e1, e2 = X[1] - X[0], X[2] - X[0]
    n = np.cross(e1, e2)
    area = 0.5 * np.linalg.norm(n)
    n /= 2 * area
    a1 = e1 / np.linalg.norm(e1)
    a2 = np.cross(n, a1)
    xy = np.array([[(X[i] - X[0]) @ a1, (X[i] - X[0]) @ a2] for i in range(3)])
    b = np.array([xy[1, 1] - xy[2, 1], xy[2, 1] - xy[0, 1], xy[0, 1] - xy[1, 1]]) / (2 * area)
    c = np.array([xy[2, 0] - xy[1, 0], xy[0, 0] - xy[2, 0], xy[1, 0] - xy[0, 0]]) / (2 * area)
    B = np.zeros((3, 9))
    for i in range(3):
        B[0, 3 * i:3 * i + 3] = b[i] * a1
        B[1, 3 * i:3 * i + 3] = c[i] * a2
        B[2, 3 * i:3 * i + 3] = c[i] * a1 + b[i] * a2
    return B, area


def tangent_projector(normals):
    """[9, 9]: each vertex's displacement projected on its tangent plane (normals [3, 3])."""
    P = np.zeros((9, 9))
    for i in range(3):
        P[3 * i:3 * i + 3, 3 * i:3 * i + 3] = np.eye(3) - np.outer(normals[i], normals[i])
    return P


def hoop_strain(normals, shape_values, radius):
    """[3, 9]: the hoop strain w/R (ε11 = ε22) of w = Σ N_i (u_i · n_i) at a point where the
    vertex shape functions are `shape_values`."""
    H = np.zeros((3, 9))
    for i in range(3):
        H[0, 3 * i:3 * i + 3] = H[1, 3 * i:3 * i + 3] = shape_values[i] * normals[i] / radius
    return H
