#!/usr/bin/python3
# Degree purity of a free sphere's modes, from its modal-model file: u_r = φ·x̂ at the vertices,
# projected on the real spherical harmonics of degree ≤ 24, orthonormalized on the vertices'
# area weights (sphere_probe.py). Each mode is assigned its largest degree; per degree the table
# gives the modes, how many hold ≥ 0.99 of their ∮u_r² in it (the test's criterion), their
# frequencies, purities and the share above degree 24 (mesh-scale radial roughness). Needs
# h5py and scipy (/usr/bin/python3 on Debian: python3-h5py, python3-scipy).
#   shellsound modes sphere.obj --thickness 1e-5 --mass consistent --modes 100 -o s.modes.h5
#   /usr/bin/python3 scripts/sphere_mode_purity.py s.modes.h5
import sys

import h5py
import numpy as np

from sphere_probe import harmonic_basis, print_purity_table, vertex_weights

f = h5py.File(sys.argv[1], "r")
vertices = f["mesh/vertices"][:]
triangles = f["mesh/triangles"][:]
shapes = f["modes/shapes"][:]
x = vertices - vertices.mean(0)
radial = x / np.linalg.norm(x, axis=1)[:, None]
weight = vertex_weights(vertices, triangles)
basis, degree = harmonic_basis(radial, weight)
print_purity_table(f["modes/frequencies"][:], np.einsum("mvk,vk->mv", shapes, radial), weight, basis, degree)
