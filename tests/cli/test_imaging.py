"""The image path through the tool: bcid surface, mesh image, mesh surface, voxelize, warp and
dice on label images written here (NRRD written by hand, so that the geometry on disk is known
to the byte), checked with numpy and meshio. Run with /usr/bin/python3."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ARGS = None
AXES_MM = np.array([22.0, 15.0, 12.0])  # the ellipsoid's semi-axes


def load(path):
    with open(path) as f:
        return json.load(f)


def run(*args):
    return subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True)


def rotation(degrees, axis):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * k @ k


def write_nrrd(path, values, spacing_mm, origin_mm, direction):
    """values[i, j, k] on disk with i fastest; world(ijk) = origin + direction diag(spacing) ijk (LPS)."""
    nx, ny, nz = values.shape
    dirs = " ".join("(%r,%r,%r)" % tuple(direction[:, a] * spacing_mm[a]) for a in range(3))
    header = ("NRRD0004\ntype: float\ndimension: 3\nspace: left-posterior-superior\n"
              f"sizes: {nx} {ny} {nz}\nspace directions: {dirs}\nkinds: domain domain domain\n"
              "endian: little\nencoding: raw\n"
              "space origin: (%r,%r,%r)\n\n" % tuple(origin_mm))
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.asarray(values, "<f4").transpose(2, 1, 0).tobytes())


class Grid:
    """An oblique grid and the world positions (mm) of its voxel centres."""

    def __init__(self, size=(56, 48, 44), spacing=(1.0, 0.9, 1.1), origin=(-40.0, 25.0, 12.0),
                 direction=None):
        self.size, self.spacing, self.origin = np.array(size), np.array(spacing), np.array(origin)
        self.direction = rotation(25, (1, 2, 2)) if direction is None else direction
        ijk = np.stack(np.meshgrid(*[np.arange(n) for n in size], indexing="ij"), axis=-1)
        self.world = self.origin + (ijk * self.spacing) @ self.direction.T
        self.centre = self.origin + self.direction @ ((self.size - 1) / 2 * self.spacing)

    def voxel_volume_mm3(self):
        return float(np.prod(self.spacing))


def ellipsoid(grid, label=3, background=1):
    q = (grid.world - grid.centre) @ rotation(30, (0, 1, 1))  # into the ellipsoid's frame
    inside = np.sum((q / AXES_MM) ** 2, axis=-1) <= 1
    return np.where(inside, label, background).astype(float)


def read_nrrd(path):
    """The values of a NRRD written by bcid (ITK: raw or gzip)."""
    import gzip
    with open(path, "rb") as f:
        data = f.read()
    head, body = data.split(b"\n\n", 1)
    fields = dict(line.split(": ", 1) for line in head.decode().splitlines()[1:] if ": " in line)
    sizes = [int(n) for n in fields["sizes"].split()]
    if fields["encoding"] in ("gzip", "gz"):
        body = gzip.decompress(body)
    dtype = {"short": "<i2", "float": "<f4", "int16": "<i2", "signed short": "<i2"}[fields["type"]]
    return np.frombuffer(body, dtype).reshape(sizes[::-1]).transpose(2, 1, 0), fields


class ImagePath(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.d = cls.tmp.name
        cls.grid = Grid()
        cls.labels = ellipsoid(cls.grid)
        cls.labels_path = os.path.join(cls.d, "labels.nrrd")
        write_nrrd(cls.labels_path, cls.labels, cls.grid.spacing, cls.grid.origin, cls.grid.direction)
        cls.label_volume_mm3 = (cls.labels == 3).sum() * cls.grid.voxel_volume_mm3()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.d, name)

    def test_surface_overlays_the_label_in_world_millimetres(self):
        r = run("surface", self.labels_path, "--label", 3, "-o", self.path("liver.stl"), "--output-unit", "mm",
                "--summary", self.path("surface.json"), "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        import meshio
        s = meshio.read(self.path("liver.stl"))
        tri = s.cells_dict["triangle"]
        p = s.points
        # Within half a voxel of the analytic ellipsoid (first-order distance), in LPS mm.
        q = (p - self.grid.centre) @ rotation(30, (0, 1, 1))
        f = np.sum((q / AXES_MM) ** 2, axis=1) - 1
        distance = np.abs(f) / np.linalg.norm(2 * q / AXES_MM ** 2, axis=1)
        self.assertLess(distance.max(), 0.5 * self.grid.spacing.min())
        # Closed and outward: the enclosed volume is the label's.
        a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        volume = np.sum(np.einsum("ij,ij->i", a, np.cross(b, c))) / 6
        self.assertAlmostEqual(volume / self.label_volume_mm3, 1.0, delta=0.02)
        summary = load(self.path("surface.json"))
        self.assertEqual(summary["command"], "surface")
        self.assertEqual(summary["label_voxels"], int((self.labels == 3).sum()))
        self.assertEqual(summary["grid"]["frame"], "LPS")
        np.testing.assert_allclose(summary["grid"]["origin_m"], self.grid.origin / 1000, atol=1e-12)

    def test_voxelize_and_dice(self):
        r = run("surface", self.labels_path, "--label", 3, "-o", self.path("ellipsoid.stl"), "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        # The label itself, voxelized back onto its own grid through a mesh of it: a mesh of the
        # beam makes the check independent of CGAL.
        r = run("mesh", "beam", "--nodes", 9, 7, 7, "--size", 30, 20, 20, "--length-unit", "mm", "-o", self.path("beam.vtu"))
        self.assertEqual(r.returncode, 0, r.stderr)
        import meshio
        beam = meshio.read(self.path("beam.vtu"))
        beam.points = beam.points + (self.grid.centre / 1000 - beam.points.mean(axis=0))
        meshio.write(self.path("beam_c.vtu"), beam)
        r = run("voxelize", self.path("beam_c.vtu"), "--like", self.labels_path, "-o", self.path("beam.nrrd"),
                "--value", 5, "--summary", self.path("vox.json"), "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        values, fields = read_nrrd(self.path("beam.nrrd"))
        self.assertEqual([int(n) for n in fields["sizes"].split()], list(self.grid.size))
        # Every voxel centre inside the (rotated-grid) box is labelled, none outside.
        lo, hi = beam.points.min(axis=0) * 1000, beam.points.max(axis=0) * 1000
        inside = np.all((self.grid.world >= lo - 1e-9) & (self.grid.world <= hi + 1e-9), axis=-1)
        np.testing.assert_array_equal(values == 5, inside)
        self.assertEqual(load(self.path("vox.json"))["labelled_voxels"], int(inside.sum()))
        # Dice of the box with the ellipsoid, against numpy's count.
        write_nrrd(self.path("box.nrrd"), np.where(inside, 3.0, 0.0), self.grid.spacing, self.grid.origin,
                   self.grid.direction)
        r = run("dice", self.labels_path, self.path("box.nrrd"), "--label", 3, "--json")
        self.assertEqual(r.returncode, 0, r.stderr)
        both = np.sum((self.labels == 3) & inside)
        expected = 2 * both / ((self.labels == 3).sum() + inside.sum())
        self.assertAlmostEqual(json.loads(r.stdout)["dice"], expected, places=12)
        r = run("dice", self.labels_path, self.labels_path, "--label", 3)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(r.stdout.startswith("dice 1.000000"), r.stdout)

    def test_warp_by_a_translation_moves_the_label(self):
        # A rigid translation by whole voxels along the grid's axes: the warped label is the
        # label shifted by exactly those voxels, wherever the pulled-back point stays inside.
        r = run("mesh", "beam", "--nodes", 7, 7, 7, "--size", 80, 80, 80, "--length-unit", "mm", "-o", self.path("cube.vtu"))
        self.assertEqual(r.returncode, 0, r.stderr)
        import meshio
        cube = meshio.read(self.path("cube.vtu"))
        cube.points = cube.points + (self.grid.centre / 1000 - cube.points.mean(axis=0))
        meshio.write(self.path("source.vtu"), cube)
        shift_vox = np.array([3, -2, 1])
        t = self.grid.direction @ (shift_vox * self.grid.spacing) / 1000
        moved = meshio.Mesh(cube.points + t, cube.cells)
        meshio.write(self.path("moved.vtu"), moved)
        r = run("warp", "--source-mesh", self.path("source.vtu"), "--registered", self.path("moved.vtu"),
                "--image", self.labels_path, "--reference", self.labels_path, "-o", self.path("warped.nrrd"),
                "--labels", "--summary", self.path("warp.json"), "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        warped, _ = read_nrrd(self.path("warped.nrrd"))
        expected = np.zeros_like(self.labels)
        src = [slice(max(0, -s), n - max(0, s)) for s, n in zip(shift_vox, self.grid.size)]
        dst = [slice(max(0, s), n - max(0, -s)) for s, n in zip(shift_vox, self.grid.size)]
        expected[tuple(dst)] = self.labels[tuple(src)]
        np.testing.assert_array_equal(warped[tuple(dst)], expected[tuple(dst)])
        s = load(self.path("warp.json"))
        self.assertEqual(s["inside_voxels"] + s["outside_voxels"], int(np.prod(self.grid.size)))
        self.assertGreater(s["inside_voxels"], 0)
        dice = run("dice", self.path("warped.nrrd"), self.labels_path, "--label", 3, "--json")
        self.assertEqual(dice.returncode, 0, dice.stderr)
        self.assertLess(json.loads(dice.stdout)["dice"], 0.95)  # it did move

    def test_mesh_image_and_mesh_surface(self):
        r = run("mesh", "image", self.labels_path, "--label", 3, "-o", self.path("mesh.vtu"),
                "--target-elements", 6500, "--summary", self.path("mesh.json"), "-q")
        if "BCID_WITH_CGAL=OFF" in r.stderr:
            self.skipTest("a build without CGAL")
        self.assertEqual(r.returncode, 0, r.stderr)
        import meshio
        m = meshio.read(self.path("mesh.vtu"))
        x, tets = m.points, m.cells_dict["tetra"]
        e = [x[tets[:, k]] - x[tets[:, 0]] for k in (1, 2, 3)]
        volumes = np.einsum("ij,ij->i", e[0], np.cross(e[1], e[2])) / 6
        self.assertGreater(volumes.min(), 0)
        self.assertAlmostEqual(volumes.sum() * 1e9 / self.label_volume_mm3, 1.0, delta=0.02)
        self.assertAlmostEqual(len(tets) / 6500, 1.0, delta=0.1)
        self.assertEqual(len(np.unique(tets)), len(x))  # no unused node
        summary = load(self.path("mesh.json"))
        self.assertEqual(summary["mesh"]["tetrahedra"], len(tets))
        # Voxelized back onto the grid it came from: Dice close to 1.
        r = run("voxelize", self.path("mesh.vtu"), "--like", self.labels_path, "-o", self.path("back.nrrd"), "--value", 3, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        dice = json.loads(run("dice", self.labels_path, self.path("back.nrrd"), "--label", 3, "--json").stdout)["dice"]
        self.assertGreater(dice, 0.95)
        # The same organ from its surface.
        r = run("surface", self.labels_path, "--label", 3, "-o", self.path("organ.stl"), "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        r = run("mesh", "surface", self.path("organ.stl"), "-o", self.path("from_surface.vtu"),
                "--target-elements", 3000, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        m = meshio.read(self.path("from_surface.vtu"))
        self.assertAlmostEqual(len(m.cells_dict["tetra"]) / 3000, 1.0, delta=0.15)


class ImagePathBadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name
        self.grid = Grid(size=(20, 20, 20))
        self.labels = os.path.join(self.d, "labels.nrrd")
        write_nrrd(self.labels, ellipsoid(self.grid), self.grid.spacing, self.grid.origin, self.grid.direction)

    def tearDown(self):
        self.tmp.cleanup()

    def expect_error(self, args, *fragments, written=None):
        r = run(*args)
        self.assertEqual(r.returncode, 1, r.stderr)
        for fragment in fragments:
            self.assertIn(fragment, r.stderr)
        if written:
            self.assertFalse(os.path.exists(written), written)
            leftovers = [f for f in os.listdir(os.path.dirname(written)) if ".tmp-" in f]
            self.assertEqual(leftovers, [])

    def test_errors_name_the_file_and_write_nothing(self):
        out = os.path.join(self.d, "out.stl")
        self.expect_error(("surface", os.path.join(self.d, "missing.nii.gz"), "--label", 1, "-o", out),
                          "missing.nii.gz: no such file", written=out)
        with open(os.path.join(self.d, "broken.nii"), "w") as f:
            f.write("this is no NIfTI")
        self.expect_error(("surface", os.path.join(self.d, "broken.nii"), "--label", 1, "-o", out),
                          "broken.nii", written=out)
        self.expect_error(("surface", self.labels, "--label", 9, "-o", out),
                          "labels.nrrd: label 9 is absent (labels present: 1, 3)", written=out)
        other = os.path.join(self.d, "other.nrrd")
        g = Grid(size=(20, 20, 21))
        write_nrrd(other, ellipsoid(g), g.spacing, g.origin, g.direction)
        self.expect_error(("dice", self.labels, other), "the grids differ", "20 x 20 x 21")
        self.expect_error(("dice", self.labels, self.labels, "--label", 7), "label 7 is in neither image")
        # A mesh far from the image's grid.
        r = run("mesh", "beam", "-o", os.path.join(self.d, "beam.vtu"))
        self.assertEqual(r.returncode, 0, r.stderr)
        vox = os.path.join(self.d, "vox.nrrd")
        self.expect_error(("voxelize", os.path.join(self.d, "beam.vtu"), "--like", self.labels, "-o", vox),
                          "covers no voxel centre", written=vox)
        warped = os.path.join(self.d, "warped.nrrd")
        self.expect_error(("warp", "--source-mesh", os.path.join(self.d, "beam.vtu"), "--registered",
                           os.path.join(self.d, "missing.vtu"), "--image", self.labels, "--reference", self.labels,
                           "-o", warped), "missing.vtu", written=warped)
        self.expect_error(("surface", self.labels, "--label", 3, "-o", os.path.join(self.d, "s.xyz")),
                          "s.xyz", written=os.path.join(self.d, "s.xyz"))

    def test_background_label_missed_target_and_dice_summary(self):
        out = os.path.join(self.d, "organ.stl")
        self.expect_error(("surface", self.labels, "--label", 0, "-o", out), "label 0 is the background", written=out)
        mesh = os.path.join(self.d, "organ.vtu")
        summary = os.path.join(self.d, "mesh.json")
        # The mesher is CGAL's (GPL): a permissive build refuses the mesh commands whatever the input.
        probe = run("mesh", "image", self.labels, "--label", 3, "-o", os.path.join(self.d, "probe.vtu"), "-q")
        if "BCID_WITH_CGAL=OFF" not in probe.stderr:
            self.expect_error(("mesh", "image", self.labels, "--label", 0, "-o", mesh), "label 0 is the background",
                              written=mesh)
            # Far fewer tetrahedra than the surface criteria allow: met as closely as it can, and said.
            r = run("mesh", "image", self.labels, "--label", 3, "-o", mesh, "--target-elements", 20, "--summary", summary)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("for a target of 20 after", r.stderr)
            self.assertIn("for a target of 20 after", load(summary)["warnings"][0])
            # A surface in mm meshed as metres: said (an organ of 60 m).
            r = run("surface", self.labels, "--label", 3, "-o", out, "--output-unit", "mm", "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            r = run("mesh", "surface", out, "-o", mesh, "--summary", summary)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("m across, read in m; if its unit is another, give --surface-length-unit", r.stderr)
            self.assertIn("--surface-length-unit", load(summary)["warnings"][0])
        r = run("dice", self.labels, self.labels, "--label", 3, "--summary", os.path.join(self.d, "dice.json"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(load(os.path.join(self.d, "dice.json"))["dice"], 1.0)

    def test_a_bad_summary_path_leaves_no_output(self):
        # The summary's folder is missing: refused before the surface is made (it was written,
        # then the run failed).
        out = os.path.join(self.d, "organ.stl")
        summary = os.path.join(self.d, "no", "summary.json")
        self.expect_error(("surface", self.labels, "--label", 3, "-o", out, "--summary", summary),
                          "summary.json: cannot write, directory", written=out)
        vox = os.path.join(self.d, "vox.nrrd")
        r = run("mesh", "beam", "--size", 10, 10, 10, "--length-unit", "mm", "-o", os.path.join(self.d, "cube.vtu"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.expect_error(("voxelize", os.path.join(self.d, "cube.vtu"), "--like", self.labels, "-o", vox,
                           "--summary", summary), "summary.json: cannot write, directory", written=vox)

    def test_warp_refuses_meshes_in_different_units(self):
        # A source and a registered mesh both in mm, the registered one read as metres (the
        # default: registered.vtu is in metres): every voxel fell outside the mesh, exit 0.
        import meshio
        r = run("mesh", "beam", "--size", 10, 10, 10, "--length-unit", "mm", "-o", os.path.join(self.d, "cube.vtu"))
        self.assertEqual(r.returncode, 0, r.stderr)
        cube = meshio.read(os.path.join(self.d, "cube.vtu"))
        cube.points = 1000 * cube.points + (self.grid.centre - 1000 * cube.points.mean(axis=0))
        mm = os.path.join(self.d, "cube_mm.vtu")
        meshio.write(mm, cube)
        warped = os.path.join(self.d, "warped.nrrd")
        self.expect_error(("warp", "--source-mesh", mm, "--registered", mm, "--image", self.labels,
                           "--reference", self.labels, "-o", warped, "--length-unit", "mm"),
                          "the registered mesh is 1e+03 times the size of the source", "--registered-length-unit",
                          written=warped)
        r = run("warp", "--source-mesh", mm, "--registered", mm, "--image", self.labels, "--reference", self.labels,
                "-o", warped, "--length-unit", "mm", "--registered-length-unit", "mm", "--labels", "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        values, _ = read_nrrd(warped)
        np.testing.assert_array_equal(values, ellipsoid(self.grid))  # the identity


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
