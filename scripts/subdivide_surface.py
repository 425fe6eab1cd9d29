#!/usr/bin/python3
"""Re-triangulates a surface without changing its shape: each triangle is split into four at its
edge midpoints (shared midpoints are merged). Usage: subdivide_surface.py IN OUT [LEVELS]."""
import sys

import meshio
import numpy as np


def subdivide(points, triangles):
    edges = {}
    pts = list(points)

    def midpoint(a, b):
        key = (min(a, b), max(a, b))
        if key not in edges:
            edges[key] = len(pts)
            pts.append(0.5 * (points[a] + points[b]))
        return edges[key]

    out = []
    for a, b, c in triangles:
        ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
        out += [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
    return np.array(pts), np.array(out)


def main():
    m = meshio.read(sys.argv[1])
    points = m.points.astype(float)
    # STL stores every corner: merge coincident points first.
    points, inverse = np.unique(np.round(points, 12), axis=0, return_inverse=True)
    triangles = inverse.reshape(-1)[np.concatenate([c.data for c in m.cells if c.type == "triangle"])]
    for _ in range(int(sys.argv[3]) if len(sys.argv) > 3 else 1):
        points, triangles = subdivide(points, triangles)
    meshio.write(sys.argv[2], meshio.Mesh(points, [("triangle", triangles)]))
    print(f"{sys.argv[2]}: {len(points)} vertices, {len(triangles)} triangles")


if __name__ == "__main__":
    main()
