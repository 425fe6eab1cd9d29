"""End-to-end tests of `bcid evaluate`: metrics.json against numpy on the same files, zero error
for identical inputs, a known perturbation, the figures, and bad input."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ARGS = None
TOLERANCE = 1e-12  # relative, for statistics recomputed from the same files
# Scenario 1's force recovery (issue 11's floors): the identified force lies at the clamped ends,
# each end's resultant is found and the totals balance.
NEAR_FRACTION_MIN = 0.9   # of the identified force magnitude within 5 % of the size of the ends
REGION_ERROR_MAX = 0.1    # relative error of each end's resultant
GLOBAL_BALANCE_MAX = 0.02  # the floor: identified forces balance the weight within 2 %
NEAR_FRACTION = 0.05       # --near-fraction default
DATA_TOLERANCE = 0.02      # --data-tolerance default


def run(*args, cwd=None):
    return subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True, cwd=cwd)


def simulate(scene, out):
    r = run("simulate", os.path.join(ARGS.source, "examples", scene), "--out", out, "-q")
    assert r.returncode == 0, r.stderr
    return os.path.join(out, "deformed.vtu")


def register(truth_dir, out):
    r = run("register", "--source", os.path.join(ARGS.source, "examples", "beam.vtu"),
            "--target", os.path.join(truth_dir, "surface.stl"), "--young-modulus", 5000,
            "--poisson-ratio", 0.45, "--density", 1000, "--gravity", 0, -9.81, 0, "--out", out, "-q")
    assert r.returncode == 0, r.stderr
    return os.path.join(out, "registered.vtu")


def surface_nodes(mesh):
    """Nodes on the boundary of a meshio tet mesh: those of the faces used by one tet."""
    faces = np.sort(np.concatenate([mesh.cells_dict["tetra"][:, c] for c in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3))]), axis=1)
    unique, count = np.unique(faces, axis=0, return_counts=True)
    return np.unique(unique[count == 1])


def nearest_within(points, targets, distance):
    """For each point, the index into `targets` of the nearest target within `distance`, or -1."""
    if len(targets) == 0:
        return np.full(len(points), -1)
    d = np.linalg.norm(points[:, None, :] - targets[None, :, :], axis=2)
    nearest = d.argmin(axis=1)
    return np.where(d[np.arange(len(points)), nearest] <= distance, nearest, -1)


def recovery_by_numpy(truth, registered, kept=None):
    """Force recovery of docs/metrics.md recomputed by brute force on two meshio meshes: the near
    fraction and, per true node, the identified force counted for it (#true x 3)."""
    x, ft, fr = truth.points, truth.point_data["constraint_force"], registered.point_data["constraint_force"]
    true = np.flatnonzero(np.linalg.norm(ft, axis=1) > 0) if kept is None else kept
    size = np.linalg.norm(x.max(axis=0) - x.min(axis=0))
    nearest = nearest_within(x, x[true], NEAR_FRACTION * size)
    magnitude = np.linalg.norm(fr, axis=1)
    counted = np.zeros((len(true), 3))
    np.add.at(counted, nearest[nearest >= 0], fr[nearest >= 0])
    return {"size": size, "true": true, "fraction": magnitude[nearest >= 0].sum() / magnitude.sum(), "counted": counted}


def write_copy(mesh, path, drop=(), **changes):
    """Writes `mesh` (meshio) to `path` with point arrays replaced (changes) or dropped."""
    import meshio
    point_data = {k: v for k, v in mesh.point_data.items() if k not in drop}
    points = changes.pop("points", mesh.points)
    point_data.update(changes)
    meshio.write(path, meshio.Mesh(points, mesh.cells, point_data=point_data, cell_data=mesh.cell_data))
    return path


class Evaluate(unittest.TestCase):
    """Scenario 1 (beam fixed at both ends) simulated, registered and evaluated."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        d = cls.dir.name
        cls.truth = simulate("beam-fixed-both-ends.json", os.path.join(d, "s1"))
        cls.registered = register(os.path.join(d, "s1"), os.path.join(d, "r1"))
        cls.out = os.path.join(d, "e1")
        cls.result = run("evaluate", "--truth", cls.truth, "--registered", cls.registered, "--out", cls.out)

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def metrics(self, out=None):
        with open(os.path.join(out or self.out, "metrics.json")) as f:
            return json.load(f)

    def evaluate(self, truth, registered, name, *extra):
        out = os.path.join(self.dir.name, name)
        r = run("evaluate", "--truth", truth, "--registered", registered, "--out", out, "-q", *extra)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stderr, "")  # -q
        return self.metrics(out)

    def test_exit_code_progress_and_keys(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertIn("metrics.json", self.result.stderr)  # progress on stderr
        m = self.metrics()
        self.assertEqual(m["nodes"], 1080)
        for key in ("n", "mean", "median", "max", "q1", "q3", "outlier_threshold", "outliers", "zero_truth_nodes"):
            self.assertIn(key, m["von_mises_rel_error"])
        for key in ("mean", "max"):
            self.assertIn(key, m["displacement_error_m"])
            self.assertIn(key, m["surface_distance_m"])
        f = m["forces"]
        for key in ("truth_resultant_N", "identified_resultant_N", "truth_moment_Nm", "identified_moment_Nm"):
            self.assertEqual(len(f[key]), 3)
        for key in ("resultant_rel_error", "moment_rel_error", "threshold_fraction"):
            self.assertIn(key, f)
        for key in ("precision", "recall", "f1", "match_distance_m"):
            self.assertIn(key, f["localisation"])
        for key in ("mean_angle_deg", "spread_radius_m", "compared_nodes"):
            self.assertIn(key, f["direction"])
        # summary.json repeats the headline figures for scripts.
        with open(os.path.join(self.out, "summary.json")) as fs:
            s = json.load(fs)
        self.assertEqual(s["command"], "evaluate")
        self.assertEqual(s["nodes"], 1080)
        self.assertEqual(s["von_mises_rel_error_mean"], m["von_mises_rel_error"]["mean"])
        self.assertEqual(s["von_mises_rel_error_max"], m["von_mises_rel_error"]["max"])
        self.assertEqual(s["localisation_precision"], f["localisation"]["precision"])
        self.assertEqual(s["localisation_recall"], f["localisation"]["recall"])
        self.assertEqual(s["hausdorff_distance_m"], m["surface_distance_m"]["max"])
        self.assertGreater(s["wall_time_s"], 0.0)

    def test_force_recovery_keys_and_summary(self):
        m, f = self.metrics(), self.metrics()["forces"]
        for key in ("size_m", "near_fraction", "distance_m", "truth_nodes", "loaded_nodes", "near_nodes",
                    "identified_force_N", "near_force_N", "force_fraction"):
            self.assertIn(key, f["near_truth"])
        for key in ("distance_m", "significant_share", "count", "significant", "worst_rel_error", "worst_region",
                    "unassigned_force_N", "regions"):
            self.assertIn(key, f["truth_regions"])
        for key in ("kind", "kind_code", "nodes", "centroid_m", "truth_resultant_N", "identified_resultant_N",
                    "identified_nodes", "share", "rel_error"):
            self.assertIn(key, f["truth_regions"]["regions"][0])
        for key in ("truth_resultant_N", "identified_resultant_N", "truth_magnitude_N", "rel_error"):
            self.assertIn(key, f["global_balance"])
        u = f["under_data"]
        self.assertEqual((u["data"], u["tolerance_m"], u["tolerance_fraction"]), (None, None, DATA_TOLERANCE))
        self.assertEqual(u["kept_truth_nodes"], u["truth_nodes"])
        self.assertEqual(f["near_truth"]["near_fraction"], NEAR_FRACTION)
        self.assertAlmostEqual(f["near_truth"]["distance_m"], NEAR_FRACTION * f["near_truth"]["size_m"], delta=1e-15)
        with open(os.path.join(self.out, "summary.json")) as fs:
            s = json.load(fs)
        self.assertEqual(s["force_fraction_near_truth"], f["near_truth"]["force_fraction"])
        self.assertEqual(s["near_truth_distance_m"], f["near_truth"]["distance_m"])
        self.assertEqual(s["truth_regions"], f["truth_regions"]["count"])
        self.assertEqual(s["region_balance_worst_rel_error"], f["truth_regions"]["worst_rel_error"])
        self.assertEqual(s["global_balance_rel_error"], f["global_balance"]["rel_error"])
        self.assertEqual(s["truth_constraint_nodes"], u["truth_nodes"])
        self.assertEqual(s["truth_constraint_nodes_kept"], u["kept_truth_nodes"])

    def test_force_recovery_matches_numpy(self):
        import meshio
        t, r = meshio.read(self.truth), meshio.read(self.registered)
        expected = recovery_by_numpy(t, r)
        f = self.metrics()["forces"]
        self.assertAlmostEqual(f["near_truth"]["size_m"], expected["size"], delta=TOLERANCE * expected["size"])
        self.assertEqual(f["near_truth"]["truth_nodes"], len(expected["true"]))
        self.assertAlmostEqual(f["near_truth"]["force_fraction"], expected["fraction"], delta=TOLERANCE)
        # Scenario 1's true nodes are the two clamped ends, z = 0 and z = 0.06 m, both fixed.
        ft = t.point_data["constraint_force"]
        z = t.points[expected["true"], 2]
        regions = f["truth_regions"]["regions"]
        self.assertEqual(len(regions), 2)
        for end in (z < 0.03, z > 0.03):
            region = min(regions, key=lambda g: abs(g["centroid_m"][2] - z[end].mean()))
            self.assertEqual(region["kind"], "fixed")
            self.assertEqual(region["nodes"], int(end.sum()))
            np.testing.assert_allclose(region["truth_resultant_N"], ft[expected["true"][end]].sum(axis=0), atol=1e-15)
            np.testing.assert_allclose(region["identified_resultant_N"], expected["counted"][end].sum(axis=0), atol=1e-15)
        fr = r.point_data["constraint_force"]
        g = f["global_balance"]
        balance = np.linalg.norm(fr.sum(axis=0) - ft.sum(axis=0)) / np.linalg.norm(ft, axis=1).sum()
        self.assertAlmostEqual(g["rel_error"], balance, delta=1e-12)

    def test_scenario_one_recovers_the_supports(self):
        f = self.metrics()["forces"]
        self.assertGreater(f["near_truth"]["force_fraction"], NEAR_FRACTION_MIN)
        t = f["truth_regions"]
        self.assertEqual((t["count"], t["significant"]), (2, 2))  # both ends carry half the weight
        for region in t["regions"]:
            self.assertLess(region["rel_error"], REGION_ERROR_MAX)
        self.assertLess(t["worst_rel_error"], REGION_ERROR_MAX)
        self.assertLess(f["global_balance"]["rel_error"], GLOBAL_BALANCE_MAX)

    def test_data_restricts_the_true_nodes(self):
        """A point cloud (in mm) of the truth surface's near half: only the z = 0 end is under it."""
        import meshio
        t, r = meshio.read(self.truth), meshio.read(self.registered)
        surface = surface_nodes(t)
        half = t.points[surface[t.points[surface, 2] < 0.03]]
        path = os.path.join(self.dir.name, "half.xyz")
        np.savetxt(path, 1000.0 * half)
        m = self.evaluate(self.truth, self.registered, "data", "--data", path, "--data-length-unit", "mm")
        f = m["forces"]
        full = recovery_by_numpy(t, r)
        distance = np.linalg.norm(t.points[full["true"], None, :] - half[None, :, :], axis=2).min(axis=1)
        kept = full["true"][distance <= DATA_TOLERANCE * full["size"]]
        self.assertTrue(0 < len(kept) < len(full["true"]))
        u = f["under_data"]
        self.assertEqual((u["data"], u["length_unit"]), (path, "mm"))
        self.assertAlmostEqual(u["tolerance_m"], DATA_TOLERANCE * full["size"], delta=1e-15)
        self.assertEqual((u["truth_nodes"], u["kept_truth_nodes"]), (len(full["true"]), len(kept)))
        self.assertEqual(f["truth_regions"]["count"], 1)  # the far end is dropped
        self.assertEqual(f["truth_regions"]["regions"][0]["nodes"], len(kept))
        self.assertAlmostEqual(f["near_truth"]["force_fraction"], recovery_by_numpy(t, r, kept)["fraction"], delta=TOLERANCE)
        self.assertLess(f["near_truth"]["force_fraction"], NEAR_FRACTION_MIN)  # the far end's force is not near
        self.assertEqual(f["global_balance"], self.metrics()["forces"]["global_balance"])  # over every node

    def test_statistics_match_numpy_on_the_same_files(self):
        import meshio
        t, r = meshio.read(self.truth), meshio.read(self.registered)
        st, sr = t.point_data["von_mises"], r.point_data["von_mises"]
        e = np.abs(sr - st) / st
        q1, med, q3 = np.quantile(e, [0.25, 0.5, 0.75])
        v = self.metrics()["von_mises_rel_error"]
        self.assertEqual(v["n"], 1080)
        for key, expected in (("mean", e.mean()), ("median", med), ("max", e.max()), ("q1", q1), ("q3", q3),
                              ("outlier_threshold", q3 + 1.5 * (q3 - q1))):
            self.assertAlmostEqual(v[key], expected, delta=TOLERANCE * max(1.0, abs(expected)), msg=key)
        self.assertEqual(v["outliers"], int((e > q3 + 1.5 * (q3 - q1)).sum()))
        d = np.linalg.norm(r.points - t.points, axis=1)
        self.assertAlmostEqual(self.metrics()["displacement_error_m"]["mean"], d.mean(), delta=1e-15)
        self.assertAlmostEqual(self.metrics()["displacement_error_m"]["max"], d.max(), delta=1e-15)
        ft, fr = t.point_data["constraint_force"], r.point_data["constraint_force"]
        f = self.metrics()["forces"]
        np.testing.assert_allclose(f["truth_resultant_N"], ft.sum(axis=0), atol=1e-15)
        np.testing.assert_allclose(f["identified_resultant_N"], fr.sum(axis=0), atol=1e-15)
        self.assertAlmostEqual(f["truth_threshold_N"], 0.05 * np.linalg.norm(ft, axis=1).max(), delta=1e-15)

    def test_scenario_one_is_well_registered(self):
        m = self.metrics()
        self.assertLess(m["von_mises_rel_error"]["median"], 0.02)
        self.assertLess(m["displacement_error_m"]["max"], 1e-3)
        self.assertLess(m["surface_distance_m"]["max"], 1e-4)
        f = m["forces"]
        self.assertLess(f["resultant_rel_error"], 1e-6)  # both carry the weight
        self.assertGreater(f["localisation"]["precision"], 0.9)
        self.assertGreater(f["localisation"]["recall"], 0.9)
        self.assertLess(f["direction"]["mean_angle_deg"], 30.0)

    def test_writes_numbers_not_pictures(self):
        """The figures are the report's and bcid.figures' (python/bcid/figures.py)."""
        self.assertEqual(sorted(os.listdir(self.out)), [".bcid-outputs.json", "metrics.json", "summary.json"])
        self.assertNotIn("figures", self.metrics())

    def test_identical_inputs_give_zero_error(self):
        m = self.evaluate(self.truth, self.truth, "same")
        v = m["von_mises_rel_error"]
        self.assertEqual((v["max"], v["median"], v["outliers"]), (0.0, 0.0, 0))
        self.assertEqual(m["displacement_error_m"]["max"], 0.0)
        self.assertEqual(m["surface_distance_m"]["max"], 0.0)
        f = m["forces"]
        self.assertEqual(f["resultant_rel_error"], 0.0)
        self.assertEqual(f["moment_rel_error"], 0.0)
        self.assertEqual((f["localisation"]["precision"], f["localisation"]["recall"], f["localisation"]["f1"]), (1.0, 1.0, 1.0))
        self.assertEqual(f["direction"]["mean_angle_deg"], 0.0)
        self.assertEqual(f["near_truth"]["force_fraction"], 1.0)
        self.assertEqual(f["truth_regions"]["worst_rel_error"], 0.0)
        self.assertEqual(f["global_balance"]["rel_error"], 0.0)

    def test_known_perturbation(self):
        """Stress and forces 10 % higher, every node 1 mm higher (along the supports' resultant,
        so the moment also grows by exactly 10 %)."""
        import meshio
        t = meshio.read(self.truth)
        path = write_copy(t, os.path.join(self.dir.name, "perturbed.vtu"), points=t.points + [0.0, 1e-3, 0.0],
                          von_mises=1.1 * t.point_data["von_mises"],
                          constraint_force=1.1 * t.point_data["constraint_force"])
        m = self.evaluate(self.truth, path, "perturbed")
        v = m["von_mises_rel_error"]
        for key in ("mean", "median", "max", "q1", "q3", "outlier_threshold"):
            self.assertAlmostEqual(v[key], 0.1, delta=1e-12, msg=key)
        self.assertEqual(v["outliers"], 0)
        self.assertAlmostEqual(m["displacement_error_m"]["mean"], 1e-3, delta=1e-15)
        self.assertAlmostEqual(m["displacement_error_m"]["max"], 1e-3, delta=1e-15)
        self.assertAlmostEqual(m["surface_distance_m"]["max"], 1e-3, delta=2e-5)
        f = m["forces"]
        self.assertAlmostEqual(f["resultant_rel_error"], 0.1, delta=1e-9)
        self.assertAlmostEqual(f["moment_rel_error"], 0.1, delta=1e-6)
        self.assertEqual(f["localisation"]["f1"], 1.0)
        self.assertAlmostEqual(f["direction"]["mean_angle_deg"], 0.0, delta=1e-6)

    def test_options_reach_the_metrics(self):
        m = self.evaluate(self.truth, self.registered, "options", "--force-threshold", 0.2,
                          "--match-distance", 0.0, "--spread-radius", 0.004, "--near-fraction", 0.1,
                          "--data", os.path.join(os.path.dirname(self.truth), "surface.stl"), "--data-tolerance", 0.05)
        f = m["forces"]
        self.assertEqual(f["near_truth"]["near_fraction"], 0.1)
        self.assertAlmostEqual(f["near_truth"]["distance_m"], 0.1 * f["near_truth"]["size_m"], delta=1e-15)
        self.assertEqual(f["truth_regions"]["distance_m"], f["near_truth"]["distance_m"])
        self.assertEqual(f["under_data"]["tolerance_fraction"], 0.05)
        self.assertAlmostEqual(f["under_data"]["tolerance_m"], 0.05 * f["near_truth"]["size_m"], delta=1e-15)
        # The whole truth surface as the data: every true node is under it.
        self.assertEqual(f["under_data"]["kept_truth_nodes"], f["under_data"]["truth_nodes"])
        self.assertEqual(f["threshold_fraction"], 0.2)
        self.assertEqual(f["localisation"]["match_distance_m"], 0.0)
        self.assertEqual(f["direction"]["spread_radius_m"], 0.004)
        self.assertLess(f["localisation"]["truth_nodes"], self.metrics()["forces"]["localisation"]["truth_nodes"])


class EvaluateBadInput(unittest.TestCase):
    """Each bad input: non-zero exit, a message naming the file and the problem, no metrics.json
    (not even one left from an earlier run)."""

    @classmethod
    def setUpClass(cls):
        import meshio
        cls.dir = tempfile.TemporaryDirectory()
        cls.truth = simulate("beam-fixed-both-ends.json", os.path.join(cls.dir.name, "s1"))
        cls.mesh = meshio.read(cls.truth)

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def expect_failure(self, truth, registered, *needles, extra=(), stale=True):
        out = os.path.join(self.dir.name, "out")
        os.makedirs(out, exist_ok=True)
        if stale:
            for name in ("metrics.json", "summary.json"):
                with open(os.path.join(out, name), "w") as f:
                    f.write("{}")
        r = run("evaluate", "--truth", truth, "--registered", registered, "--out", out, *extra)
        self.assertNotEqual(r.returncode, 0, r.stderr)
        for needle in needles:
            self.assertIn(needle, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "metrics.json")))
        self.assertFalse(os.path.exists(os.path.join(out, "summary.json")))
        return r

    def test_mismatched_node_counts(self):
        small = os.path.join(self.dir.name, "small.vtu")
        self.assertEqual(run("mesh", "beam", "--nodes", 3, 3, 3, "-o", small).returncode, 0)
        self.expect_failure(self.truth, small, "small.vtu", "27 nodes", "1080", "share their nodes")

    def test_missing_arrays(self):
        path = write_copy(self.mesh, os.path.join(self.dir.name, "noforce.vtu"), drop=("constraint_force",))
        self.expect_failure(self.truth, path, "noforce.vtu", "missing point array 'constraint_force'")
        path = write_copy(self.mesh, os.path.join(self.dir.name, "nostress.vtu"), drop=("von_mises",))
        self.expect_failure(path, self.truth, "nostress.vtu", "missing point array 'von_mises'")

    def test_wrong_array_width(self):
        path = write_copy(self.mesh, os.path.join(self.dir.name, "wide.vtu"),
                          von_mises=np.repeat(self.mesh.point_data["von_mises"][:, None], 3, axis=1))
        self.expect_failure(self.truth, path, "wide.vtu", "'von_mises' has 3 components")

    def test_zero_stress_everywhere(self):
        path = write_copy(self.mesh, os.path.join(self.dir.name, "zero.vtu"),
                          von_mises=np.zeros(len(self.mesh.points)))
        self.expect_failure(path, self.truth, "zero.vtu", "zero at every node")

    def test_missing_file(self):
        self.expect_failure(self.truth, os.path.join(self.dir.name, "nothere.vtu"), "nothere.vtu", "no such file")

    def test_bad_options(self):
        # Rejected while parsing the arguments, before the command touches anything.
        self.expect_failure(self.truth, self.truth, "--force-threshold", extra=("--force-threshold", 2), stale=False)
        self.expect_failure(self.truth, self.truth, "--match-distance", extra=("--match-distance", -1), stale=False)
        self.expect_failure(self.truth, self.truth, "--near-fraction", extra=("--near-fraction", -0.1), stale=False)
        self.expect_failure(self.truth, self.truth, "--data-length-unit", extra=("--data-length-unit", "km"), stale=False)

    def test_bad_constraint_kind(self):
        kind = self.mesh.point_data["constraint_kind"].astype(float)
        kind[5] = 0.5
        path = write_copy(self.mesh, os.path.join(self.dir.name, "halfkind.vtu"), constraint_kind=kind)
        self.expect_failure(path, self.truth, "halfkind.vtu", "'constraint_kind'", "node 5")

    def test_bad_data(self):
        missing = os.path.join(self.dir.name, "nodata.xyz")
        self.expect_failure(self.truth, self.truth, "nodata.xyz", extra=("--data", missing))
        few = os.path.join(self.dir.name, "few.xyz")
        np.savetxt(few, self.mesh.points[:3])
        self.expect_failure(self.truth, self.truth, "few.xyz", extra=("--data", few))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
