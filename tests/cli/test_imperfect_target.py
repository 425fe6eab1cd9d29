"""Tests of scripts/imperfect_target.py: each mode's counts on an icosphere, determinism, help
and bad arguments."""
import argparse
import os
import subprocess
import sys
import tempfile
import unittest

import meshio
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "scripts"))
from icosphere import icosphere as unit_icosphere  # noqa: E402

ARGS = None
RADIUS = 0.05  # m


def icosphere(levels):
    """Icosahedron subdivided `levels` times, on the sphere of radius RADIUS, faces outward."""
    points, faces = unit_icosphere(levels)
    return RADIUS * points, faces


def edge_counts(faces):
    counts = {}
    for tri in faces:
        for k in range(3):
            a, b = int(tri[k]), int(tri[(k + 1) % 3])
            counts[(min(a, b), max(a, b))] = counts.get((min(a, b), max(a, b)), 0) + 1
    return counts


def normals_by_vertex_set(points, faces):
    """Face normal (area vector) for each set of three corner coordinates."""
    out = {}
    for tri in faces:
        p = points[tri]
        key = tuple(sorted(tuple(np.round(q, 12)) for q in p))
        out.setdefault(key, []).append(np.cross(p[1] - p[0], p[2] - p[0]))
    return out


class ImperfectTarget(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        cls.points, cls.faces = icosphere(3)  # 642 vertices, 1280 triangles
        cls.input = os.path.join(cls.dir.name, "sphere.stl")
        meshio.write(cls.input, meshio.Mesh(cls.points, [("triangle", cls.faces)]), binary=True)
        cls.points, cls.faces = cls.read(cls.input)  # as float32 STL gives them back

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    @staticmethod
    def read(path):
        m = meshio.read(path)
        return m.points, np.concatenate([c.data for c in m.cells if c.type == "triangle"])

    def run_script(self, *args):
        return subprocess.run([sys.executable, ARGS.script, *map(str, args)], capture_output=True,
                              text=True)

    def make(self, mode, extension=".stl", *extra, seed=0):
        out = os.path.join(self.dir.name, f"{mode}-{seed}{extension}")
        r = self.run_script(mode, self.input, out, "--seed", seed, *extra)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(mode, r.stdout)
        return out

    def test_help_lists_every_mode(self):
        r = self.run_script("--help")
        self.assertEqual(r.returncode, 0, r.stderr)
        for mode in ("holes", "flip", "duplicate", "nonmanifold", "all", "partial", "cloud",
                     "cloud-normals", "--seed"):
            self.assertIn(mode, r.stdout)

    def test_holes_remove_two_percent_in_small_separate_holes(self):
        points, faces = self.read(self.make("holes"))
        removed = 1 - len(faces) / len(self.faces)
        self.assertGreaterEqual(removed, 0.015)
        self.assertLessEqual(removed, 0.03)
        counts = edge_counts(faces)
        boundary = sum(1 for c in counts.values() if c == 1)
        self.assertGreater(boundary, 0)
        self.assertEqual(max(counts.values()), 2)  # still edge-manifold
        self.assertEqual(len(points), len(self.points))  # no vertex lost: holes are apart

    def test_flip_reverses_one_percent(self):
        points, faces = self.read(self.make("flip"))
        self.assertEqual(len(faces), len(self.faces))
        before = normals_by_vertex_set(self.points, self.faces)
        after = normals_by_vertex_set(points, faces)
        self.assertEqual(before.keys(), after.keys())
        reversed_ = sum(1 for k in before if np.dot(before[k][0], after[k][0]) < 0)
        self.assertEqual(reversed_, round(0.01 * len(self.faces)))

    def test_duplicate_adds_copies_of_existing_triangles(self):
        points, faces = self.read(self.make("duplicate"))
        self.assertEqual(len(faces), len(self.faces) + round(0.01 * len(self.faces)))
        self.assertEqual(len({tuple(sorted(t)) for t in faces}), len(self.faces))

    def test_nonmanifold_adds_fins_off_the_surface(self):
        points, faces = self.read(self.make("nonmanifold"))
        self.assertEqual(len(faces), len(self.faces) + 3)
        self.assertEqual(len(points), len(self.points) + 3)
        self.assertEqual(sum(1 for c in edge_counts(faces).values() if c == 3), 3)
        radii = np.linalg.norm(points[len(self.points):], axis=1)
        self.assertTrue(np.all(np.abs(radii - RADIUS) > 1e-4), radii)

    def test_all_combines_every_defect(self):
        points, faces = self.read(self.make("all"))
        distinct = {tuple(sorted(t)) for t in faces}
        counts = edge_counts(list(distinct))  # duplicates aside: the fins' edges have 3
        self.assertEqual(sum(1 for c in counts.values() if c == 3), 3)
        self.assertGreater(sum(1 for c in counts.values() if c == 1), 0)
        kept = len(self.faces) - round(0.02 * len(self.faces))
        self.assertEqual(len(faces) - len(distinct), round(0.01 * kept))  # the duplicates
        unique_faces = len(distinct) - 3
        self.assertGreaterEqual(1 - unique_faces / len(self.faces), 0.015)
        self.assertLessEqual(1 - unique_faces / len(self.faces), 0.03)

    def test_partial_keeps_the_half_facing_the_viewer(self):
        view = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
        points, faces = self.read(self.make("partial", ".stl", "--view", *view))
        p = points[faces]
        normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        self.assertTrue(np.all(normals @ view > 0))
        self.assertGreater(len(faces), 0.45 * len(self.faces))
        self.assertLess(len(faces), 0.55 * len(self.faces))
        self.assertLess(len(points), len(self.points))  # the unused vertices are dropped

    def test_clouds_with_and_without_normals(self):
        cloud = np.loadtxt(self.make("cloud", ".xyz"))
        self.assertEqual(cloud.shape, (len(self.points), 3))
        self.assertLess(np.abs(np.linalg.norm(cloud, axis=1) - RADIUS).max(), 1e-6)
        cloud = np.loadtxt(self.make("cloud-normals", ".xyz"))
        self.assertEqual(cloud.shape, (len(self.points), 6))
        normals = cloud[:, 3:]
        self.assertLess(np.abs(np.linalg.norm(normals, axis=1) - 1).max(), 1e-12)
        radial = cloud[:, :3] / np.linalg.norm(cloud[:, :3], axis=1)[:, None]
        self.assertGreater(np.einsum("ij,ij->i", normals, radial).min(), 0.99)

    def test_same_seed_same_output_and_another_seed_differs(self):
        def content(path):
            with open(path, "rb") as f:
                return f.read()
        first = content(self.make("all", seed=3))
        os.rename(os.path.join(self.dir.name, "all-3.stl"), os.path.join(self.dir.name, "a.stl"))
        self.assertEqual(first, content(self.make("all", seed=3)))
        self.assertNotEqual(first, content(self.make("all", seed=4)))

    def test_wrong_output_kind_is_refused(self):
        r = self.run_script("cloud", self.input, os.path.join(self.dir.name, "c.stl"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(".xyz", r.stderr)
        r = self.run_script("holes", self.input, os.path.join(self.dir.name, "h.xyz"))
        self.assertNotEqual(r.returncode, 0)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--source", required=True, help="the repository root")
    ARGS, rest = parser.parse_known_args()
    ARGS.script = os.path.join(ARGS.source, "scripts", "imperfect_target.py")
    unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
