"""Several configurations: bcid register with "configurations" (the change of loads onto each, or
the rest shape and absolute loads), bcid predict, and their bad inputs. The truths are made by
bench/configurations.py (bcid simulate from a known rest shape). Run with /usr/bin/python3."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import unittest

import meshio
import numpy as np

ARGS = None


def run(*args):
    return subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True)


def bench():
    sys.path.insert(0, os.path.join(ARGS.source, "bench"))
    import configurations
    return configurations


class AbsoluteLoads(unittest.TestCase):
    def check_floors(self, row):
        # The rest shape within 10 % of the largest displacement between the configurations.
        self.assertLess(row["rest_error_fraction"], 0.10, row)
        for name, c in row["configurations"].items():
            self.assertTrue(c["converged"], name)
            self.assertLess(c["balance_rel_error"], 0.02, name)  # each carries its weight
            self.assertTrue(c["fixed_patch_found"], name)        # the held patch in all three
            # Localisation: the registrations from the rest shape hold its held support
            # (absolute.hold_support), whose shear the sliding rows alone spread over the next
            # rings of nodes (precision 0.22-0.84 without).
            self.assertGreaterEqual(c["precision"], 0.8, name)
            self.assertGreaterEqual(c["recall"], 0.8, name)
        # Identified from the first two, the third predicted within 25 % of the distance
        # between the first and the third.
        self.assertLess(row["prediction"]["predicted_fraction"], 0.25, row["prediction"])

    def test_the_beam_gives_its_rest_shape_forces_and_third_configuration(self):
        with tempfile.TemporaryDirectory() as d:
            row = bench().case(ARGS.bcid, ARGS.source, d, 100000.0, "beam")
            with open(os.path.join(d, "registered", "summary.json")) as f:
                summary = json.load(f)
            rest = meshio.read(os.path.join(d, "registered", "rest.vtu"))
        self.check_floors(row)
        self.assertEqual(summary["loads"], "absolute")
        self.assertEqual([c["name"] for c in summary["configurations"]], ["0deg", "90deg", "180deg"])
        self.assertEqual(summary["absolute"]["held_nodes"], 36)  # the end face, 6 x 6 nodes
        self.assertTrue(summary["absolute"]["options"]["hold_support"])
        self.assertEqual(int(rest.point_data["held"].sum()), 36)
        self.assertTrue(np.all(np.abs(rest.points[rest.point_data["held"].ravel() > 0.5, 2]) < 1e-9))
        # The source's absolute forces off the held face: the plane under the free end, carrying
        # a share of the weight upwards.
        f = rest.point_data["source_absolute_force"]
        off = rest.point_data["held"].ravel() < 0.5
        self.assertGreater(f[off, 1].sum(), 0.0)
        self.assertLess(f[off, 1].sum(), 1000.0 * 6e-6 * 9.81)

    def test_a_sofa_liver_gives_its_rest_shape_and_third_configuration(self):
        if not os.path.exists(os.path.join(ARGS.source, "..", "shared", "data", "sofa", "liver.msh")):
            self.skipTest("shared SOFA data not found")
        if "Gmsh SDK" not in run("--version").stdout:
            self.skipTest("built without Gmsh: liver.msh cannot be read")
        with tempfile.TemporaryDirectory() as d:
            row = bench().case(ARGS.bcid, ARGS.source, d, 20000.0, "liver")
        self.check_floors(row)


class ConfigurationRuns(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = cls.tmp.name
        cls.folders, _, _ = bench().truth(ARGS.bcid, ARGS.source, cls.dir, 200000.0, "beam")
        cls.gravity = bench().ORGANS["beam"]["gravity"]

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def config(self, names, loads="change", **extra):
        c = {"source": "source.vtu",
             "material": {"young_modulus": 200000.0, "poisson_ratio": 0.45, "density": 1000.0},
             "loads": loads,
             "configurations": [{"name": n, "target": os.path.join(self.folders[n], "surface.vtu"),
                                 "gravity": self.gravity[n]} for n in names]}
        c.update(extra)
        path = os.path.join(self.dir, "config.json")
        with open(path, "w") as f:
            json.dump(c, f)
        return path, c

    def test_the_change_of_loads_onto_each_configuration(self):
        path, _ = self.config(["0deg", "90deg"])
        out = os.path.join(self.dir, "change")
        r = run("register", path, "--out", out, "-q", "--report")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        self.assertEqual(s["loads"], "change")
        self.assertEqual(s["source_configuration"], "0deg")
        self.assertEqual(s["outputs"], ["0deg/", "90deg/"])
        mass = 1000.0 * 6e-6  # of the rest shape; the loaded source's volume differs by < 1e-5
        for c in s["configurations"]:
            for name in ("registered.vtu", "control_points.vtu", "boundary_conditions.json", "report.html", "summary.json"):
                self.assertTrue(os.path.exists(os.path.join(out, c["folder"], name)), name)
            with open(os.path.join(out, c["folder"], "summary.json")) as f:
                own = json.load(f)
            self.assertEqual(own["gravity_source_m_s2"], self.gravity["0deg"])
            change = np.array(c["gravity_m_s2"]) - np.array(self.gravity["0deg"])
            self.assertAlmostEqual(c["total_weight_N"], mass * np.linalg.norm(change), delta=1e-5 * mass * 9.81)
            # The identified forces carry the change of the weight: -m (g - g_source).
            np.testing.assert_allclose(c["identified_resultant_N"], -mass * change, rtol=1e-5, atol=1e-5 * mass * 9.81)

    def test_one_configuration_says_absolute_loads_need_more(self):
        path, _ = self.config(["90deg"])
        out = os.path.join(self.dir, "one")
        r = run("register", path, "--out", out, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "summary.json")) as f:
            self.assertIn("absolute loads cannot be separated", json.load(f)["note"])
        path, _ = self.config(["90deg"], loads="absolute")
        r = run("register", path, "--out", os.path.join(self.dir, "one-absolute"), "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("at least two configurations", r.stderr)

    def test_bad_configurations_are_refused(self):
        out = os.path.join(self.dir, "bad")
        path, c = self.config(["0deg", "90deg"])
        del c["configurations"][1]["gravity"]
        with open(path, "w") as f:
            json.dump(c, f)
        r = run("register", path, "--out", out, "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("configurations[1]: 'gravity' is missing", r.stderr)
        # Another organ: the target scaled by 1.3 encloses 2.2 times the volume.
        surface = meshio.read(os.path.join(self.folders["90deg"], "surface.vtu"))
        big = os.path.join(self.dir, "big.vtu")
        meshio.write(big, meshio.Mesh(1.3 * surface.points, surface.cells))
        path, c = self.config(["0deg", "90deg"])
        c["configurations"][1]["target"] = big
        with open(path, "w") as f:
            json.dump(c, f)
        r = run("register", path, "--out", out, "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("not the same organ", r.stderr)
        self.assertIn("big.vtu", r.stderr)
        path, c = self.config(["0deg", "0deg"])
        r = run("register", path, "--out", out, "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("used twice", r.stderr)
        path, c = self.config(["0deg", "90deg"], loads="absolute", absolute={"hold_support": "yes"})
        r = run("register", path, "--out", out, "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("hold_support", r.stderr)
        path, c = self.config(["0deg", "90deg"], gravity=[0, -9.81, 0])
        r = run("register", path, "--out", out, "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("per configuration", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "summary.json")))

    def test_predict_needs_absolute_loads(self):
        path, _ = self.config(["0deg", "90deg"])
        out = os.path.join(self.dir, "for-predict")
        self.assertEqual(run("register", path, "--out", out, "-q").returncode, 0)
        r = run("predict", "--identified", out, "--gravity", 0, 9.81, 0, "--out", os.path.join(self.dir, "p"), "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("loads: absolute", r.stderr)
        r = run("predict", "--identified", os.path.join(self.dir, "nowhere"), "--gravity", 0, 9.81, 0, "--out",
                os.path.join(self.dir, "p"), "-q")
        self.assertEqual(r.returncode, 1)
        self.assertIn("summary.json", r.stderr)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
