#!/usr/bin/python3
"""A liver-like wedge made in numpy: 25 cm long, 16 cm wide, up to 5.6 cm thick on one side and a
thin flap on the other, with a domed top; a closed, outward STL surface in metres, for
`bcid mesh surface`. It is the shape of the 2026-12-24 sweep of organs nobody here had tried
(bench/RESULTS.md, Robustness), whose flap droops by about 9 cm under gravity at 3 kPa.
Usage: bench/wedge_liver.py OUT.stl"""
import os
import sys

import meshio
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
from icosphere import icosphere  # noqa: E402

LENGTH = 0.25  # m


def wedge(u):
    """The wedge as a map of the unit sphere (before scaling to LENGTH)."""
    x, y, z = u[:, 0], u[:, 1], u[:, 2]
    thick = 0.06 + 0.94 * ((x + 1) / 2) ** 1.3
    top = 0.04 * z * thick + 0.012 * (1 - y ** 2) * ((x + 1) / 2)  # domed top
    return np.stack([0.125 * x, 0.08 * y * (1 - 0.25 * x), top], axis=1)


def relax(shape, u, faces, iterations=200, step=0.5):
    """Tangential relaxation of the surface x = shape(u), u on the unit sphere: each vertex moves
    toward its 1-ring centroid within the surface's tangent plane (better triangles at the thin
    flap), its parameter kept on the sphere."""
    rings = [set() for _ in range(len(u))]
    for a, b, c in faces:
        rings[a] |= {b, c}
        rings[b] |= {a, c}
        rings[c] |= {a, b}
    width = max(len(r) for r in rings)
    index = np.array([sorted(r) + [-1] * (width - len(r)) for r in rings])
    mask = index >= 0
    index = np.where(mask, index, 0)
    h = 1e-6
    axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    for _ in range(iterations):
        x = shape(u)
        d = (x[index] * mask[..., None]).sum(1) / mask.sum(1)[:, None] - x
        a = np.cross(u, axis)
        a /= np.linalg.norm(a, axis=1)[:, None]
        b = np.cross(u, a)
        J = np.stack([(shape(u + h * a) - shape(u - h * a)) / (2 * h),
                      (shape(u + h * b) - shape(u - h * b)) / (2 * h)], axis=2)  # n x 3 x 2
        w = np.linalg.solve(np.einsum("nij,nik->njk", J, J), np.einsum("nij,ni->nj", J, d)[..., None])[..., 0]
        u = u + step * (w[:, :1] * a + w[:, 1:] * b)
        u /= np.linalg.norm(u, axis=1)[:, None]
    return u


def write_wedge_liver(path):
    """Writes the wedge (5120 triangles, outward) to path in metres; returns its points."""
    u, faces = icosphere(4)
    points = wedge(relax(wedge, u, faces))
    points *= LENGTH / np.ptp(points[:, 0])
    c = points.mean(axis=0)
    a, b, d = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    if np.einsum("ij,ij->i", a - c, np.cross(b - c, d - c)).sum() < 0:
        faces = faces[:, ::-1].copy()
    meshio.write(path, meshio.Mesh(points, [("triangle", faces)]), binary=True)
    return points


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    write_wedge_liver(sys.argv[1])
