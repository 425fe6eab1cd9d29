"""End-to-end tests of the bcid command-line tool: exit codes, messages and outputs as a client
(meshio, json) sees them."""
import argparse
import json
import re
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

from sofa_data import sofa_liver_vtu

ARGS = None


def read_json(path):
    with open(path) as f:
        return json.load(f)


def run(*args, cwd=None):
    return subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True, cwd=cwd)


def write_vtk(path, points, tets, cell_type=10):
    """Legacy ASCII .vtk unstructured grid (cell_type 10 = tetra, 12 = hexahedron)."""
    n = {10: 4, 12: 8}[cell_type]
    with open(path, "w") as f:
        f.write("# vtk DataFile Version 4.2\ntest\nASCII\nDATASET UNSTRUCTURED_GRID\n")
        f.write(f"POINTS {len(points)} double\n")
        for p in points:
            f.write(" ".join(repr(float(x)) for x in p) + "\n")
        f.write(f"CELLS {len(tets)} {len(tets) * (n + 1)}\n")
        for t in tets:
            f.write(f"{n} " + " ".join(map(str, t)) + "\n")
        f.write(f"CELL_TYPES {len(tets)}\n" + f"{cell_type}\n" * len(tets))


def sofa_liver(test, directory):
    """The coarse SOFA liver as a .vtu in directory (sofa_data.sofa_liver_vtu)."""
    return sofa_liver_vtu(test, ARGS.source, directory)


def simulated_sofa_liver(test, directory, **scene):
    """The SOFA liver (sofa_liver) simulated by `bcid simulate` into directory/truth with the
    scene's other keys (gravity, fixed, obstacles), E 3 kPa, nu 0.45, 1000 kg/m^3, in cm; returns
    the mesh's path."""
    mesh = sofa_liver(test, directory)
    path = os.path.join(directory, "liver.json")
    with open(path, "w") as f:
        json.dump({"mesh": mesh, "length_unit": "cm",
                   "material": {"young_modulus": 3000, "poisson_ratio": 0.45, "density": 1000}, **scene}, f)
    r = run("simulate", path, "--out", os.path.join(directory, "truth"), "-q")
    test.assertEqual(r.returncode, 0, r.stderr)
    return mesh


def scene(mesh, **overrides):
    s = {
        "mesh": mesh,
        "material": {"young_modulus": 5000.0, "poisson_ratio": 0.45, "density": 1000.0},
        "gravity": [0.0, -9.81, 0.0],
        "fixed": [{"box": {"min": [-1, -1, 0], "max": [1, 1, 0]}}],
    }
    s.update(overrides)
    return s


class Info(unittest.TestCase):
    def test_text_and_json(self):
        beam = os.path.join(ARGS.source, "examples", "beam.vtu")
        r = run("info", beam)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("1080", r.stdout)
        r = run("info", beam, "--json")
        j = json.loads(r.stdout)
        self.assertEqual(j["nodes"], 1080)
        self.assertEqual(j["elements"], 4350)
        self.assertAlmostEqual(j["volume_m3"], 6e-6, delta=1e-18)
        self.assertEqual(j["inverted_elements"], 0)

    def test_length_unit(self):
        liver = os.path.join(ARGS.source, "..", "shared", "data", "sofa", "liver.msh")
        if not os.path.exists(liver):
            self.skipTest("shared data absent")
        r = run("info", liver, "--json", "--length-unit", "cm")
        if "without Gmsh" in r.stderr:
            self.skipTest("built without Gmsh")
        j = json.loads(r.stdout)
        extent = np.array(j["bounding_box_m"]["max"]) - np.array(j["bounding_box_m"]["min"])
        self.assertLess(abs(extent.max() - 0.065), 0.005)


class MeshBeam(unittest.TestCase):
    def test_default_is_the_paper_beam_and_matches_the_bundled_file(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "beam.vtu")
            r = run("mesh", "beam", "-o", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            import meshio
            m = meshio.read(out)
            self.assertEqual(len(m.points), 1080)
            self.assertEqual(sum(len(c.data) for c in m.cells if c.type == "tetra"), 4350)
            bundled = meshio.read(os.path.join(ARGS.source, "examples", "beam.vtu"))
            np.testing.assert_array_equal(m.points, bundled.points)

    def test_custom_size_and_msh(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "b.msh")
            r = run("mesh", "beam", "--nodes", 3, 4, 5, "--size", 1, 2, 3, "--length-unit", "cm", "-o", out)
            if "without Gmsh" in r.stderr:
                self.skipTest("built without Gmsh")
            self.assertEqual(r.returncode, 0, r.stderr)
            j = json.loads(run("info", out, "--json").stdout)
            self.assertEqual(j["nodes"], 60)
            self.assertEqual(j["elements"], 2 * 3 * 4 * 6)
            self.assertAlmostEqual(j["bounding_box_m"]["max"][2], 0.03, delta=1e-15)


class Simulate(unittest.TestCase):
    def test_scenario_one(self):
        with tempfile.TemporaryDirectory() as d:
            r = run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"), "--out", d)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("newton", r.stderr)  # progress on stderr
            s = read_json(os.path.join(d, "summary.json"))
            self.assertTrue(s["converged"])
            for key in ("nodes", "elements", "iterations", "final_residual_N", "total_weight_N",
                        "total_constraint_force_N", "wall_time_s"):
                self.assertIn(key, s)
            self.assertLess(abs(s["total_constraint_force_N"][1] - s["total_weight_N"]) / s["total_weight_N"], 1e-8)
            import meshio
            m = meshio.read(os.path.join(d, "deformed.vtu"))
            self.assertEqual(m.point_data["displacement"].shape, (1080, 3))
            self.assertEqual(m.point_data["constraint_force"].shape, (1080, 3))
            self.assertEqual(m.point_data["von_mises"].size, 1080)
            self.assertIn("constraint_kind", m.point_data)
            self.assertIn("von_mises", m.cell_data)
            self.assertEqual(int((m.point_data["constraint_kind"] == 1).sum()), 72)
            np.testing.assert_allclose(m.point_data["constraint_force"].sum(axis=0)[1], s["total_weight_N"], rtol=1e-8)
            surf = meshio.read(os.path.join(d, "surface.stl"))
            self.assertEqual(len(surf.points), 632)
            self.assertLess(surf.points[:, 1].min(), -0.004)  # it sags, in metres


    def test_inverted_elements_are_warned_and_counted(self):
        # A 2 x 2 x 1 cm block held on its base and softer than its weight: the co-rotational
        # law converges with elements turned inside out (a warning, the count in summary.json),
        # or does not converge and says how many are inverted; neo-Hookean converges with none.
        with tempfile.TemporaryDirectory() as d:
            block = os.path.join(d, "block.vtu")
            r = run("mesh", "beam", "--nodes", "4", "4", "3", "--size", "0.02", "0.02", "0.01", "-o", block)
            self.assertEqual(r.returncode, 0, r.stderr)

            def simulate(name, young, law):
                scene = os.path.join(d, name + ".json")
                with open(scene, "w") as f:
                    json.dump({"mesh": block, "material": {"young_modulus": young, "poisson_ratio": 0.45,
                                                           "density": 1000.0, "law": law},
                               "gravity": [0, 0, -9.81],
                               "fixed": [{"half_space": {"point": [0, 0, 0], "normal": [0, 0, 1]}}]}, f)
                out = os.path.join(d, name)
                return run("simulate", scene, "--out", out), read_json(os.path.join(out, "summary.json"))

            r, s = simulate("folded", 100.0, "corotational")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertGreater(s["inverted_elements"], 0)
            self.assertIn(f"converged with {s['inverted_elements']} of 108 elements inverted", s["warnings"][0])
            self.assertIn("inverted", r.stderr)
            r, s = simulate("failed", 35.0, "corotational")
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertRegex(s["message"], r"; [0-9]+ of 108 elements are inverted")
            self.assertIn("neo_hookean", r.stderr)
            r, s = simulate("barrier", 35.0, "neo_hookean")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(s["inverted_elements"], 0)
            self.assertEqual(s["warnings"], [])
    def test_indenter_paths_that_fail_are_retried_in_finer_steps(self):
        # An 11 cm kidney (tests/data/kidney_small.vtu, 1627 tets) held on its lowest 15 % and
        # pushed from above by a ball to 30 % of its thickness. Both laws get there: the
        # co-rotational one (which stalled at about a quarter of the thickness until stop 43,
        # Newton cycling on a contact beside the ball) with an element passed through zero volume
        # under the ball, which the summary counts and warns of, the neo-Hookean one with none.
        # With Newton held to 5 iterations a step, the automatic steps fail: the whole path runs
        # again in four times as many, and the failure says so and names the neo-Hookean law.
        # Steps the scene gives are not retried.
        with tempfile.TemporaryDirectory() as d:
            scene = {"mesh": os.path.abspath(os.path.join(ARGS.source, "tests", "data", "kidney_small.vtu")),
                     "material": {"young_modulus": 3000.0, "poisson_ratio": 0.45, "density": 1000.0},
                     "gravity": [0, 0, 0],
                     "fixed": [{"half_space": {"point": [0, 0, -0.017472], "normal": [0, 0, 1]}}],
                     "obstacles": [{"sphere": {"center": [-0.00043766, 0.0090409, 0.035731], "radius": 0.010952},
                                    "motion": {"translation": [0, 0, -0.014861]}}]}

            def simulate(name, **changes):
                path = os.path.join(d, name + ".json")
                with open(path, "w") as f:
                    json.dump({**scene, **changes}, f)
                out = os.path.join(d, name)
                return run("simulate", path, "--out", out, "-q"), read_json(os.path.join(out, "summary.json"))

            r, s = simulate("corotational")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(s["converged"])
            self.assertEqual(s["load_factor"], 1.0)
            self.assertGreaterEqual(s["inverted_elements"], 1)
            self.assertTrue(any("inverted" in w for w in s["warnings"]), s["warnings"])
            r, s = simulate("neo_hookean", material={**scene["material"], "law": "neo_hookean"})
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(s["converged"])
            self.assertEqual(s["inverted_elements"], 0)
            r, s = simulate("automatic", solver={"max_iterations": 5})
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertRegex(s["message"], r"^([0-9]+) steps and again ([0-9]+) from the start: ")
            first, again = map(int, re.match(r"^([0-9]+) steps and again ([0-9]+)", s["message"]).groups())
            self.assertEqual(again, 4 * first)
            self.assertIn("neo_hookean", s["message"])
            self.assertLess(s["load_factor"], 1.0)
            r, s = simulate("given", load_steps=8, solver={"max_iterations": 5})
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertNotIn("from the start", s["message"])

    def test_beam_resting_on_a_ball_and_a_tilted_box(self):
        # examples/beam-on-ball-and-box.json: the cantilever falls onto a frictionless ball and a
        # tilted box and rests on both. A Newton step may not jump it past them: with each step
        # that makes or releases a contact solved again with its new curvature and kept even when
        # longer (stop 43, tried), the beam ended below both with no contact, 7.5 cm down.
        with tempfile.TemporaryDirectory() as d:
            r = run("simulate", os.path.join(ARGS.source, "examples", "beam-on-ball-and-box.json"), "--out", d, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            s = read_json(os.path.join(d, "summary.json"))
            self.assertTrue(s["converged"])
            self.assertGreater(s["contacts"], 0)
            for obstacle in s["obstacles"]:
                self.assertGreater(sum(f * f for f in obstacle["contact_force_N"]) ** 0.5, 1e-3, obstacle)
            self.assertLess(s["max_displacement_m"], 0.05)

    def simulated(self, d, name, scene_json):
        """Writes scene_json to d/name.json, runs `bcid simulate` into d/name (exit 0 asserted), and
        returns its summary."""
        with open(os.path.join(d, f"{name}.json"), "w") as f:
            json.dump(scene_json, f)
        r = run("simulate", os.path.join(d, f"{name}.json"), "--out", os.path.join(d, name), "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        return read_json(os.path.join(d, name, "summary.json"))

    def test_beam_falling_onto_a_plate_rests_on_it(self):
        # The same cantilever over a plate 4 mm thick, 10 mm below its free end: Newton's first
        # step (0.26 m) carried it wholly past the plate, and it converged hanging under it with
        # no contact. The step now stops where a surface point reaches the plate, and the summary
        # says so (steps_stopped_at_obstacles, each iteration's step_fraction).
        example = read_json(os.path.join(ARGS.source, "examples", "beam-on-ball-and-box.json"))
        example["mesh"] = os.path.join(ARGS.source, "examples", example["mesh"])
        example["obstacles"] = [{"box": {"center": [0.005, -0.012, 0.05], "size": [0.04, 0.004, 0.01]},
                                 "friction": 0.0}]
        with tempfile.TemporaryDirectory() as d:
            s = self.simulated(d, "plate", example)
            self.assertTrue(s["converged"])
            self.assertGreater(s["contacts"], 0)
            self.assertGreater(s["obstacles"][0]["contact_force_N"][1], 1e-3)
            self.assertGreaterEqual(s["steps_stopped_at_obstacles"], 1)
            fractions = [h["step_fraction"] for h in s["history"]]
            self.assertTrue(all(0.0 < f <= 1.0 for f in fractions), fractions)
            self.assertLess(min(fractions), 1.0)

    def test_material_laws(self):
        # Each law runs the paper's scenario 1 and is recorded; they sag alike but not the same.
        example = read_json(os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"))
        example["mesh"] = os.path.join(ARGS.source, "examples", example["mesh"])
        sags = {}
        with tempfile.TemporaryDirectory() as d:
            for law in ("corotational", "stvk", "neo_hookean"):
                path = os.path.join(d, f"{law}.json")
                with open(path, "w") as f:
                    json.dump({**example, "material": {**example["material"], "law": law}}, f)
                out = os.path.join(d, law)
                r = run("simulate", path, "--out", out, "-q")
                self.assertEqual(r.returncode, 0, r.stderr)
                s = read_json(os.path.join(out, "summary.json"))
                self.assertEqual(s["material"]["law"], law)
                self.assertEqual(s["material"]["young_modulus_Pa"], example["material"]["young_modulus"])
                import meshio
                sags[law] = meshio.read(os.path.join(out, "deformed.vtu")).point_data["displacement"][:, 1].min()
        for law in ("stvk", "neo_hookean"):
            self.assertLess(abs(sags[law] / sags["corotational"] - 1), 0.1)
            self.assertGreater(abs(sags[law] / sags["corotational"] - 1), 1e-6)

    def test_scenario_two(self):
        with tempfile.TemporaryDirectory() as d:
            r = run("simulate", os.path.join(ARGS.source, "examples", "beam-on-plane-with-cube.json"), "--out", d)
            self.assertEqual(r.returncode, 0, r.stderr)
            s = read_json(os.path.join(d, "summary.json"))
            self.assertTrue(s["converged"])
            self.assertGreater(s["contacts"], 20)
            self.assertLess(s["max_penetration_m"], 1e-9)
            self.assertIn("iterations", s["constraint_solver"])
            self.assertIn("final_violation_m", s["constraint_solver"])
            cube = s["rigid_bodies"][0]
            self.assertEqual(cube["name"], "cube")
            self.assertEqual(len(cube["center_m"]), 3)
            self.assertEqual(cube["velocity_m_per_s"], [0.0, 0.0, 0.0])
            self.assertLess(abs(cube["contact_force_N"][1] - cube["weight_N"]) / cube["weight_N"], 1e-6)
            import meshio
            m = meshio.read(os.path.join(d, "deformed.vtu"))
            kind = m.point_data["constraint_kind"]
            self.assertEqual(int((kind == 1).sum()), 36)
            self.assertGreater(int((kind == 2).sum()), 20)
            contact = m.point_data["contact_force"]
            np.testing.assert_allclose(m.point_data["constraint_force"][kind == 2], contact[kind == 2])
            # Supports (fixed face, plane) carry the beam and the cube.
            total = s["total_weight_N"] + s["total_rigid_body_weight_N"]
            fy = m.point_data["constraint_force"][:, 1]
            supports = fy[kind == 1].sum() + fy[(kind == 2) & (fy > 0)].sum()
            self.assertLess(abs(supports - total) / total, 1e-6)

    def test_scenario_two_with_friction(self):
        with tempfile.TemporaryDirectory() as d:
            r = run("simulate", os.path.join(ARGS.source, "examples", "beam-on-plane-with-cube-friction.json"), "--out", d)
            self.assertEqual(r.returncode, 0, r.stderr)
            s = read_json(os.path.join(d, "summary.json"))
            self.assertTrue(s["converged"])
            self.assertGreater(s["sticking_contacts"], 0)
            self.assertEqual(s["sticking_contacts"] + s["slipping_contacts"] <= s["contacts"], True)
            import meshio
            m = meshio.read(os.path.join(d, "deformed.vtu"))
            friction = m.point_data["friction_force"]
            contact = m.point_data["contact_force"]
            self.assertEqual(friction.shape, (1080, 3))
            self.assertGreater(np.abs(friction).max(), 0.0)
            # The friction is the tangential part (x, z on the plane y = const) of the contact force
            # on the plane's nodes, inside the cone of mu = 0.5.
            on_plane = (m.point_data["constraint_kind"] == 2) & (contact[:, 1] > 0)
            tangential = np.hypot(contact[on_plane, 0], contact[on_plane, 2])
            self.assertTrue(np.all(tangential <= 0.5 * contact[on_plane, 1] * (1 + 1e-9) + 1e-15))

    def test_indenter_and_turned_end(self):
        """An indenter moved into a block over load steps, and an end turned by a quarter turn:
        both converge over several load steps; summary.json records them and the indenter's
        force, which the held face balances."""
        with tempfile.TemporaryDirectory() as d:
            block = os.path.join(d, "block.vtu")
            self.assertEqual(run("mesh", "beam", "--nodes", 4, 3, 4, "--size", 0.02, 0.01, 0.02, "-o", block).returncode, 0)
            s = scene(block, gravity=[0, 0, 0], fixed=[{"box": {"min": [-1, -1, -1], "max": [1, 0, 1]}}],
                      obstacles=[{"sphere": {"center": [0.01, 0.012, 0.01], "radius": 0.002},
                                  "motion": {"translation": [0, -0.006, 0]}}])
            path = os.path.join(d, "indent.json")
            with open(path, "w") as f:
                json.dump(s, f)
            r = run("simulate", path, "--out", os.path.join(d, "indent"))
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("load step", r.stderr)
            summary = read_json(os.path.join(d, "indent", "summary.json"))
            self.assertGreater(len(summary["load_steps"]), 1)
            self.assertEqual(summary["load_factor"], 1.0)
            push = np.array(summary["obstacles"][0]["contact_force_N"])
            self.assertLess(push[1], 0.0)
            self.assertLess(np.linalg.norm(np.array(summary["total_constraint_force_N"])), 1e-8 * np.linalg.norm(push))
            self.assertAlmostEqual(summary["obstacles"][0]["reference_point_m"][1], 0.012 - 0.006, places=12)
            r36 = 0.06 / (math.pi / 2)
            s = scene(os.path.abspath(os.path.join(ARGS.source, "examples", "beam.vtu")), gravity=[0, 0, 0],
                      fixed=[{"box": {"min": [-1, -1, -1], "max": [1, 1, 0]}},
                             {"box": {"min": [-1, -1, 0.06], "max": [1, 1, 1]},
                              "motion": {"rotation": {"axis": [0, 1, 0], "angle_deg": 90, "center": [0.005, 0.005, 0.06]},
                                         "translation": [r36, 0, r36 - 0.06]}}])
            path = os.path.join(d, "turn.json")
            summary = self.simulated(d, "turn", s)
            self.assertGreater(summary["max_displacement_m"], 0.5 * r36)
            bad = dict(s, load_steps=-1)
            with open(path, "w") as f:
                json.dump(bad, f)
            r = run("simulate", path, "--out", os.path.join(d, "bad"))
            self.assertEqual(r.returncode, 1)
            self.assertIn("load_steps", r.stderr)

    def test_quiet_silences_progress(self):
        with tempfile.TemporaryDirectory() as d:
            r = run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"), "--out", d, "--quiet")
            self.assertEqual(r.returncode, 0)
            self.assertEqual(r.stderr, "")

    def test_non_convergence_is_an_error_without_results(self):
        with tempfile.TemporaryDirectory() as d:
            s = read_json(os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"))
            s["mesh"] = os.path.join(ARGS.source, "examples", "beam.vtu")
            s["solver"] = {"max_iterations": 2}
            path = os.path.join(d, "scene.json")
            with open(path, "w") as f:
                json.dump(s, f)
            out = os.path.join(d, "out")
            r = run("simulate", path, "--out", out)
            self.assertEqual(r.returncode, 2)
            self.assertIn("did not converge", r.stderr)
            self.assertFalse(os.path.exists(os.path.join(out, "deformed.vtu")))
            self.assertFalse(read_json(os.path.join(out, "summary.json"))["converged"])

    def test_an_obstacle_inside_the_body_is_not_converged(self):
        # A ball inside the beam, touching none of its surface: no contact holds it, the beam
        # sags as if it were not there. No result: exit 2 and summary.json says why.
        with tempfile.TemporaryDirectory() as d:
            s = read_json(os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"))
            s["mesh"] = os.path.join(ARGS.source, "examples", "beam.vtu")
            s["obstacles"] = [{"sphere": {"center": [0.005, 0.005, 0.03], "radius": 0.002}}]
            path = os.path.join(d, "scene.json")
            with open(path, "w") as f:
                json.dump(s, f)
            out = os.path.join(d, "out")
            r = run("simulate", path, "--out", out)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("obstacles[0] (sphere) is inside", r.stderr)
            self.assertFalse(os.path.exists(os.path.join(out, "deformed.vtu")))
            summary = read_json(os.path.join(out, "summary.json"))
            self.assertFalse(summary["converged"])
            self.assertIn("obstacles[0] (sphere) is inside", summary["message"])


class Register(unittest.TestCase):
    def test_hold_unmoved(self):
        # The fixed end faces are where they were: held, they carry the weight by shear as the
        # truth's do, face by face; the flag is recorded; bad uses are refused with exit 1.
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            common = ["--source", os.path.join(ARGS.source, "examples", "beam.vtu"), "--young-modulus", 5000,
                      "--poisson-ratio", 0.45, "--density", 1000, "--gravity", 0, -9.81, 0]
            out = os.path.join(d, "reg")
            r = run("register", *common, "--target", os.path.join(truth, "surface.stl"), "--hold-unmoved", 1e-6,
                    "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            s = read_json(os.path.join(out, "summary.json"))
            self.assertEqual(s["held_unmoved_nodes"], 72)
            self.assertGreater(s["held_dropped_control_points"], 0)
            self.assertEqual(s["options"]["hold_unmoved_m"], 1e-6)
            import meshio
            t, m = meshio.read(os.path.join(truth, "deformed.vtu")), meshio.read(os.path.join(out, "registered.vtu"))
            z = meshio.read(os.path.join(ARGS.source, "examples", "beam.vtu")).points[:, 2]
            for face in (np.abs(z) < 1e-9, np.abs(z - 0.06) < 1e-9):
                true_y = t.point_data["constraint_force"][face, 1].sum()
                self.assertLess(abs(m.point_data["constraint_force"][face, 1].sum() - true_y), 1e-4 * abs(true_y))
            for bad, message in ((["--hold-unmoved", -1e-6], "hold_unmoved must be a distance"),
                                 (["--hold-unmoved", 1e-6, "--align"], "cannot be combined with align")):
                r = run("register", *common, "--target", os.path.join(truth, "surface.stl"), *bad,
                        "--out", os.path.join(d, "bad"), "-q")
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(message, r.stderr)
                self.assertFalse(os.path.exists(os.path.join(d, "bad", "registered.vtu")))
            cloud = os.path.join(d, "cloud.xyz")
            np.savetxt(cloud, meshio.read(os.path.join(truth, "surface.stl")).points)
            r = run("register", *common, "--target", cloud, "--hold-unmoved", 1e-6, "--out", os.path.join(d, "bad"), "-q")
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assertIn("point cloud", r.stderr)

    def test_prior_exponent(self):
        # The regularised mode's force prior sum |f|^p: below 1 it is sparser. On scenario 1's
        # target with 50 um of noise, p = 0.5 leaves fewer nodes carrying force (5 % of the
        # largest) away from the fixed ends than p = 1; the value is recorded, bad ones refused.
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            import meshio
            surface = meshio.read(os.path.join(truth, "surface.stl"))
            surface.points = surface.points + np.random.default_rng(0).normal(0.0, 5e-5, surface.points.shape)
            target = os.path.join(d, "noisy.stl")
            meshio.write(target, surface)
            common = ["--source", os.path.join(ARGS.source, "examples", "beam.vtu"), "--target", target,
                      "--young-modulus", 5000, "--poisson-ratio", 0.45, "--density", 1000, "--gravity", 0, -9.81, 0,
                      "--identification", "regularised"]
            z = meshio.read(os.path.join(ARGS.source, "examples", "beam.vtu")).points[:, 2]
            away = np.minimum(z, 0.06 - z) > 0.002
            spurious = {}
            for p in (1.0, 0.5):
                out = os.path.join(d, f"reg{p}")
                r = run("register", *common, "--prior-exponent", p, "--out", out, "-q")
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(read_json(os.path.join(out, "summary.json"))["options"]["prior_exponent"], p)
                f = np.linalg.norm(meshio.read(os.path.join(out, "registered.vtu")).point_data["constraint_force"], axis=1)
                spurious[p] = int(np.count_nonzero((f >= 0.05 * f.max()) & away))
            self.assertLess(spurious[0.5], spurious[1.0], spurious)
            config = os.path.join(d, "bad.json")
            with open(config, "w") as f:
                json.dump({"prior_exponent": 1.5}, f)
            for before, after in (([], ["--prior-exponent", 0]), ([], ["--prior-exponent", 1.5]), ([config], [])):
                r = run("register", *before, *common, *after, "--out", os.path.join(d, "bad"), "-q")
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn("prior_exponent must be in (0, 1]", r.stderr)
                self.assertFalse(os.path.exists(os.path.join(d, "bad", "registered.vtu")))

    def test_noise_selection_plateau(self):
        # The plateau selection sweeps the tolerance and records the sweep; on the clean
        # scenario 1 it finds no knee and keeps the estimate, as the discrepancy mode does; a
        # name it does not know is refused from the flag and from a config.
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            common = ["--source", os.path.join(ARGS.source, "examples", "beam.vtu"), "--target",
                      os.path.join(truth, "surface.stl"), "--young-modulus", 5000, "--poisson-ratio", 0.45,
                      "--density", 1000, "--gravity", 0, -9.81, 0, "--identification", "regularised"]
            summaries = {}
            for selection in ("discrepancy", "plateau"):
                out = os.path.join(d, selection)
                r = run("register", *common, "--noise-selection", selection, "--out", out)
                self.assertEqual(r.returncode, 0, r.stderr)
                summaries[selection] = read_json(os.path.join(out, "summary.json"))
                self.assertEqual(summaries[selection]["options"]["noise_selection"], selection)
            self.assertIn("noise-level sweep: no plateau", r.stderr)
            reg = summaries["plateau"]["regularised"]
            sweep = reg["noise_sweep"]
            self.assertEqual(len(sweep), 8)
            self.assertIsNone(reg["noise_sweep_plateau"])
            levels = [p["noise_level_m"] for p in sweep]
            for a, b in zip(levels, levels[1:]):
                self.assertAlmostEqual(b / a, 2.0)
            self.assertAlmostEqual(levels[1], reg["noise_level_m"])
            self.assertAlmostEqual(reg["noise_level_m"], summaries["discrepancy"]["regularised"]["noise_level_m"])
            self.assertAlmostEqual(reg["force_sum_N"], summaries["discrepancy"]["regularised"]["force_sum_N"], places=9)
            self.assertNotIn("noise_sweep", summaries["discrepancy"]["regularised"])
            config = os.path.join(d, "bad.json")
            with open(config, "w") as f:
                json.dump({"noise_selection": "lcurve"}, f)
            for before, after, message in (([], ["--noise-selection", "lcurve"], "lcurve not in"),
                                           ([config], [], "noise_selection must be 'discrepancy' or 'plateau'")):
                r = run("register", *before, *common, *after, "--out", os.path.join(d, "bad"), "-q")
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(message, r.stderr)
                self.assertFalse(os.path.exists(os.path.join(d, "bad", "registered.vtu")))

    def test_far_points_are_reported(self):
        # The coarse SOFA liver held on its lower part and indented by about 23 % of its thickness
        # turns about the held patch; with hold_unmoved (no rigid start) it converges folded, a
        # point 0.2 mm off (over 1e-3 of the size): the log says so, the registration runs again
        # without the holds (which fits, as the run without the option does), and then with the
        # holds again from there, which converges unfolded and is the result. (At 30 % it folded
        # too until the target's corners bound to the FE corners from half an edge away.)
        with tempfile.TemporaryDirectory() as d:
            mesh = simulated_sofa_liver(self, d, gravity=[0, 0, 0],
                                        fixed=[{"half_space": {"point": [0, 0.95878, 0], "normal": [0, 1, 0]}}],
                                        obstacles=[{"sphere": {"center": [-4.1433, 4.31846, 1.18107], "radius": 0.64826},
                                                    "motion": {"translation": [0, -0.7, 0]}}])
            common = ["--source", mesh, "--source-length-unit", "cm", "--target", os.path.join(d, "truth", "surface.stl"),
                      "--young-modulus", 3000, "--poisson-ratio", 0.45, "--density", 1000, "--gravity", 0, 0, 0]
            for extra, held in (([], False), (["--hold-unmoved", 1e-6], True)):
                out = os.path.join(d, "reg" + str(held))
                r = run("register", *common, *extra, "--out", out)
                self.assertEqual(r.returncode, 0, r.stderr)
                s = read_json(os.path.join(out, "summary.json"))
                self.assertEqual("converged folded" in r.stderr, held)
                self.assertEqual("the holds again, from the registration without them" in r.stderr, held)
                self.assertFalse(any("without the holds" in w for w in s["warnings"]), s["warnings"])
                self.assertFalse(any("may have folded" in w for w in s["warnings"]), s["warnings"])
                self.assertEqual(s["held_unmoved_nodes"] > 0, held)
                self.assertEqual(s["approach"]["start"], "unheld registration" if held else "rigid")
                # The size is about 6.5 cm: unfolded is under 1e-3 of it.
                self.assertLess(s["max_control_point_distance_m"], 6.5e-5 if held else 9e-4)

    def test_regularised_fit_is_not_a_fold(self):
        # The regularised mode matches the target only within the noise level: given as 0.5 mm on
        # the coarse liver (6.5 cm), points lie over 1 % of the size off, by design, and no fold
        # is reported.
        with tempfile.TemporaryDirectory() as d:
            mesh = simulated_sofa_liver(self, d, gravity=[0, -9.81, 0],
                                        fixed=[{"half_space": {"point": [0, 4.6, 0], "normal": [0, -1, 0]}}])
            out = os.path.join(d, "reg")
            r = run("register", "--source", mesh, "--source-length-unit", "cm", "--target",
                    os.path.join(d, "truth", "surface.stl"), "--young-modulus", 3000, "--poisson-ratio", 0.45,
                    "--density", 1000, "--gravity", 0, -9.81, 0, "--identification", "regularised",
                    "--noise-level", 5e-4, "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            import meshio
            truth = meshio.read(os.path.join(d, "truth", "deformed.vtu"))
            x = truth.points - truth.point_data["displacement"]  # the source at rest (m)
            size = float(np.linalg.norm(x.max(axis=0) - x.min(axis=0)))
            self.assertGreater(s["max_control_point_distance_m"], 0.01 * size)
            self.assertNotIn("may have folded", r.stderr)
            self.assertFalse(any("may have folded" in w for w in s["warnings"]), s["warnings"])

    def test_scenario_one_outputs(self):
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            out = os.path.join(d, "reg")
            r = run("register", "--source", os.path.join(ARGS.source, "examples", "beam.vtu"),
                    "--target", os.path.join(truth, "surface.stl"), "--young-modulus", 5000,
                    "--poisson-ratio", 0.45, "--density", 1000, "--gravity", 0, -9.81, 0, "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("newton", r.stderr)
            s = read_json(os.path.join(out, "summary.json"))
            self.assertTrue(s["converged"])
            self.assertLess(s["mean_control_point_distance_m"], 1e-6)
            self.assertLess(abs(s["identified_resultant_N"][1] - s["total_weight_N"]) / s["total_weight_N"], 0.01)
            import meshio
            m = meshio.read(os.path.join(out, "registered.vtu"))
            for name, shape in (("displacement", (1080, 3)), ("constraint_force", (1080, 3)), ("force_density", (1080, 3))):
                self.assertEqual(m.point_data[name].shape, shape)
            self.assertEqual(m.point_data["von_mises"].size, 1080)
            # The control points open in meshio as vertex cells, one per point, with their arrays.
            cp = meshio.read(os.path.join(out, "control_points.vtu"))
            self.assertEqual(cp.points.shape, (632, 3))
            self.assertEqual([c.type for c in cp.cells], ["vertex"])
            self.assertEqual(sorted(cp.cells[0].data.ravel().tolist()), list(range(632)))
            for name, width in (("lambda", 1), ("normal", 3), ("force", 3), ("distance", 1)):
                self.assertEqual(cp.point_data[name].reshape(632, -1).shape, (632, width), name)
            # A point with one row pushes along its normal with its multiplier's magnitude.
            one = cp.point_data["rows"].ravel() == 1
            self.assertGreater(one.sum(), 400)
            f, lam, n = cp.point_data["force"][one], cp.point_data["lambda"].ravel()[one], cp.point_data["normal"][one]
            np.testing.assert_allclose(np.linalg.norm(f, axis=1), np.abs(lam), rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(np.abs(np.sum(f * n, axis=1)), np.abs(lam), rtol=1e-9, atol=1e-12)
            bc = read_json(os.path.join(out, "boundary_conditions.json"))
            self.assertGreaterEqual(len(bc["regions"]), 2)
            for region in bc["regions"]:
                self.assertIn(region["kind"], ("push", "pull", "mixed"))
                for key in ("nodes", "area_m2", "centroid_m", "resultant_N", "mean_pressure_Pa"):
                    self.assertIn(key, region)
            # The two largest regions sit at the two fixed ends.
            ends = sorted(region["centroid_m"][2] for region in bc["regions"][:2])
            self.assertLess(ends[0], 0.005)
            self.assertGreater(ends[1], 0.055)

    def test_coarse_target_holds_its_uncovered_nodes(self):
        """A target decimated by half leaves FE surface nodes without a control point near them:
        by default they get rows onto the target (counted in summary.json); the config key
        fill_uncovered_nodes: false turns that off."""
        import vtk
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-on-plane-with-cube.json"),
                                 "--out", truth, "-q").returncode, 0)
            reader = vtk.vtkSTLReader()
            reader.SetFileName(os.path.join(truth, "surface.stl"))
            clean = vtk.vtkCleanPolyData()
            clean.SetInputConnection(reader.GetOutputPort())
            decimate = vtk.vtkDecimatePro()
            decimate.SetInputConnection(clean.GetOutputPort())
            decimate.SetTargetReduction(0.5)
            decimate.PreserveTopologyOn()
            decimate.SplittingOff()
            writer = vtk.vtkSTLWriter()
            writer.SetFileName(os.path.join(d, "coarse.stl"))
            writer.SetInputConnection(decimate.GetOutputPort())
            writer.Write()
            summaries = {}
            for fill in (True, False):
                config = os.path.join(d, f"fill_{fill}.json")
                with open(config, "w") as f:
                    json.dump({"source": os.path.abspath(os.path.join(ARGS.source, "examples", "beam.vtu")),
                               "target": os.path.join(d, "coarse.stl"),
                               "material": {"young_modulus": 5000, "poisson_ratio": 0.45, "density": 1000},
                               "gravity": [0, -9.81, 0], "fill_uncovered_nodes": fill}, f)
                r = run("register", config, "--out", os.path.join(d, f"out_{fill}"), "-q")
                self.assertEqual(r.returncode, 0, r.stderr)
                summaries[fill] = read_json(os.path.join(d, f"out_{fill}", "summary.json"))
            self.assertLess(summaries[True]["control_points"], 632)
            self.assertGreater(summaries[True]["uncovered_fe_nodes"], 0)
            self.assertGreaterEqual(summaries[True]["uncovered_node_rows"], summaries[True]["uncovered_fe_nodes"])
            self.assertEqual(summaries[False]["uncovered_node_rows"], 0)
            self.assertEqual(summaries[True]["constraint_rows"],
                             summaries[False]["constraint_rows"] + summaries[True]["uncovered_node_rows"])

    def test_align_rotated_target(self):
        """--align on the scenario-1 target rotated by 120 degrees: summary.json records the full
        rigid transform (x_source = rotation x_target + translation) and its fit; the straight
        beam's eight symmetric poses are reported as tied. Capping the ICP at one pass warns on
        stderr and in the summary, and the registration still runs."""
        import meshio
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            surf = meshio.read(os.path.join(truth, "surface.stl"))
            axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
            a = math.radians(120.0)
            k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            turn = np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k
            surf.points = surf.points @ turn.T + np.array([0.01, -0.02, 0.005])
            rotated = os.path.join(d, "rotated.stl")
            meshio.write(rotated, surf)
            beam = os.path.join(ARGS.source, "examples", "beam.vtu")
            material = ["--young-modulus", 5000, "--poisson-ratio", 0.45, "--density", 1000]
            out = os.path.join(d, "reg")
            r = run("register", "--source", beam, "--target", rotated, *material, "--gravity", 0, -9.81, 0,
                    "--align", "--out", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("rigid alignment: RMS distance", r.stderr)
            self.assertIn("8 poses fit as well", r.stderr)
            s = read_json(os.path.join(out, "summary.json"))
            self.assertTrue(s["converged"])
            al = s["alignment"]
            rot = np.array(al["rotation"])
            self.assertEqual(rot.shape, (3, 3))
            np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
            self.assertAlmostEqual(np.linalg.det(rot), 1.0, delta=1e-12)
            self.assertAlmostEqual(math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(rot) - 1) / 2)))),
                                   al["angle_deg"], delta=1e-6)
            np.testing.assert_allclose(rot @ np.array(al["axis"]), al["axis"], atol=1e-9)
            self.assertEqual(len(al["translation_m"]), 3)
            self.assertEqual(al["starts"], 144)
            self.assertEqual(al["tied_poses"], 8)
            self.assertTrue(al["converged"])
            self.assertFalse(al["far"])
            self.assertFalse(al["deformed"])  # not far: no trimmed stage ran
            self.assertEqual(al["least_squares_trimmed_rms_m"], 0.0)
            self.assertEqual(al["deformed_keep_fraction"], 0.5)
            self.assertFalse(al["warning"])
            self.assertEqual(al["warn_rms_fraction"], 0.03)
            self.assertLess(al["rms_after_m"], 0.03 * al["source_size_m"])
            self.assertGreater(al["rms_before_m"], 10 * al["rms_after_m"])
            # The aligned target is the unrotated one up to a symmetry of the beam: the recorded
            # transform times the rotation applied is a signed permutation matrix.
            np.testing.assert_allclose(np.abs(rot @ turn), np.round(np.abs(rot @ turn)), atol=0.05)

            config = os.path.join(d, "capped.json")
            with open(config, "w") as f:
                json.dump({"source": os.path.abspath(beam), "target": rotated,
                           "material": {"young_modulus": 5000, "poisson_ratio": 0.45, "density": 1000},
                           "gravity": [0, -9.81, 0], "align": True, "alignment": {"max_iterations": 1}}, f)
            r = run("register", config, "--out", os.path.join(d, "capped"))
            self.assertIn("rigid alignment at its cap", r.stderr)
            self.assertIn("(warning above 3.00 %)", r.stderr)
            s = read_json(os.path.join(d, "capped", "summary.json"))
            self.assertFalse(s["alignment"]["converged"])
            self.assertTrue(s["alignment"]["warning"])
            with open(config, "w") as f:
                json.dump({"source": os.path.abspath(beam), "target": rotated, "alignment": {"keep_fraction": 2}}, f)
            r = run("register", config, *material, "--out", os.path.join(d, "bad"))
            self.assertEqual(r.returncode, 1)
            self.assertIn("keep_fraction", r.stderr)

    def test_errors(self):
        with tempfile.TemporaryDirectory() as d:
            beam = os.path.join(ARGS.source, "examples", "beam.vtu")
            r = run("register", "--source", beam, "--target", os.path.join(d, "none.stl"), "--out", d,
                    "--young-modulus", 5000, "--poisson-ratio", 0.45, "--density", 1000)
            self.assertEqual(r.returncode, 1)
            self.assertIn("none.stl", r.stderr)
            r = run("register", "--source", beam, "--target", beam, "--out", d)
            self.assertEqual(r.returncode, 1)
            self.assertIn("material", r.stderr)
            # A target 1 m away does not overlap the source.
            truth = os.path.join(d, "t")
            run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"), "--out", truth, "-q")
            import meshio
            surf = meshio.read(os.path.join(truth, "surface.stl"))
            surf.points[:, 0] += 1.0
            far = os.path.join(d, "far.stl")
            meshio.write(far, surf)
            r = run("register", "--source", beam, "--target", far, "--out", os.path.join(d, "o"),
                    "--young-modulus", 5000, "--poisson-ratio", 0.45, "--density", 1000)
            self.assertEqual(r.returncode, 1)
            self.assertIn("does not overlap", r.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "o", "registered.vtu")))


    def test_source_pinched_at_a_node(self):
        """SOFA's armadillo (a .vtu written by another tool) has a boundary node where two parts
        of its surface touch at a point: simulate and register take it, and say so."""
        mesh = os.path.abspath(os.path.join(ARGS.source, "..", "shared", "data", "sofa", "Armadillo_Tetra_4406.vtu"))
        if not os.path.exists(mesh):
            self.skipTest(f"{mesh}: not found")
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "armadillo.json")
            material = {"young_modulus": 3e6, "poisson_ratio": 0.45, "density": 1000}
            with open(path, "w") as f:
                json.dump({"mesh": mesh, "length_unit": "cm", "material": material, "gravity": [0, -9.81, 0],
                           "fixed": [{"half_space": {"point": [0, -3.1, 0], "normal": [0, 1, 0]}}]}, f)
            truth = os.path.join(d, "truth")
            r = run("simulate", path, "--out", truth)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("1 boundary node where parts of the surface touch at a point (node 636)", r.stderr)
            out = os.path.join(d, "registered")
            r = run("register", "--source", mesh, "--source-length-unit", "cm", "--target",
                    os.path.join(truth, "surface.stl"), "--young-modulus", 3e6, "--poisson-ratio", 0.45,
                    "--density", 1000, "--gravity", 0, -9.81, 0, "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            s = read_json(os.path.join(out, "summary.json"))
            self.assertTrue(s["converged"])
            self.assertTrue(any("node 636" in w for w in s["warnings"]), s["warnings"])
            self.assertLess(s["mean_control_point_distance_m"], 1e-6)
            self.assertLess(abs(s["identified_resultant_N"][1] - s["total_weight_N"]) / s["total_weight_N"], 1e-6)

    def test_targets_as_they_come(self):
        """A point cloud (.xyz, with and without normals, with a header and commas) and a
        target with flipped, duplicated and fin triangles register; summary.json says what was
        done; too few points is an error naming the file."""
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            import meshio
            surf = meshio.read(os.path.join(truth, "surface.stl"))
            points, faces = surf.points.astype(float), surf.cells_dict["triangle"]
            normals = np.zeros_like(points)
            for f in faces:
                n = np.cross(points[f[1]] - points[f[0]], points[f[2]] - points[f[0]])
                normals[f] += n
            normals /= np.linalg.norm(normals, axis=1)[:, None]
            beam = os.path.join(ARGS.source, "examples", "beam.vtu")
            common = ["--young-modulus", 5000, "--poisson-ratio", 0.45, "--density", 1000, "--gravity", 0, -9.81, 0]
            with_normals = os.path.join(d, "cloud.csv")
            with open(with_normals, "w") as out:
                out.write("x,y,z,nx,ny,nz\n")
                for p, n in zip(points, normals):
                    out.write(",".join(repr(float(v)) for v in (*p, *n)) + "\n")
            plain = os.path.join(d, "cloud.xyz")
            np.savetxt(plain, points)
            flipped = faces.copy()
            flipped[::50] = flipped[::50, ::-1]
            damaged = np.concatenate([flipped, faces[:5]])
            imperfect = os.path.join(d, "imperfect.stl")
            meshio.write(imperfect, meshio.Mesh(points, [("triangle", damaged)]))
            for target, cloud in ((with_normals, True), (plain, True), (imperfect, False)):
                out = os.path.join(d, os.path.basename(target) + ".reg")
                r = run("register", "--source", beam, "--target", target, *common, "--out", out)
                self.assertEqual(r.returncode, 0, r.stderr)
                s = read_json(os.path.join(out, "summary.json"))
                self.assertTrue(s["converged"])
                self.assertEqual(s["target_point_cloud"], cloud)
                self.assertEqual(s["target_points"], len(points))
                self.assertLess(abs(s["identified_resultant_N"][1] - s["total_weight_N"]) / s["total_weight_N"], 1e-6)
                self.assertIn(s["load_scale_source"], ("external forces", "constraint forces", "elastic forces"))
                self.assertGreater(s["load_scale_N"], 0.0)
                # converged in a first attempt: the normal budget, no load ramp, full steps
                self.assertEqual(s["approach"]["budget"], 50)
                self.assertFalse(s["exact_load_ramped"])
                self.assertFalse(s["exact_damped"])
                if not cloud:
                    self.assertTrue(any("flipped" in w and "duplicated" in w for w in s["warnings"]), s["warnings"])
                    self.assertIn("warning", r.stderr)
            few = os.path.join(d, "few.xyz")
            np.savetxt(few, points[:5])
            r = run("register", "--source", beam, "--target", few, *common, "--out", os.path.join(d, "few"))
            self.assertEqual(r.returncode, 1)
            self.assertIn("few.xyz", r.stderr)
            self.assertIn("at least 10", r.stderr)


class BadInput(unittest.TestCase):
    """Each bad input: non-zero exit, a message naming the file and the problem, no results."""

    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.d = self.dir.name
        self.points = [[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]

    def tearDown(self):
        self.dir.cleanup()

    def expect_failure(self, scene_dict, *needles, mesh_file=None):
        path = os.path.join(self.d, "scene.json")
        with open(path, "w") as f:
            f.write(scene_dict if isinstance(scene_dict, str) else json.dumps(scene_dict))
        out = os.path.join(self.d, "out")
        r = run("simulate", path, "--out", out)
        self.assertNotEqual(r.returncode, 0, r.stderr)
        self.assertIn("error", r.stderr)
        for needle in needles:
            self.assertIn(needle, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "deformed.vtu")))
        return r

    def good_mesh(self):
        write_vtk(os.path.join(self.d, "ok.vtk"), self.points[:4], [[0, 1, 2, 3]])
        return "ok.vtk"

    def test_missing_mesh_file(self):
        self.expect_failure(scene("nothere.vtu"), "nothere.vtu")

    def test_missing_scene_file(self):
        r = run("simulate", os.path.join(self.d, "missing.json"), "--out", self.d)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("missing.json", r.stderr)

    def test_truncated_mesh(self):
        data = open(os.path.join(ARGS.source, "examples", "beam.vtu"), "rb").read()
        open(os.path.join(self.d, "cut.vtu"), "wb").write(data[: len(data) // 2])
        self.expect_failure(scene("cut.vtu"), "cut.vtu")

    def test_wrong_cell_type(self):
        hexa = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
        write_vtk(os.path.join(self.d, "hex.vtk"), hexa, [list(range(8))], cell_type=12)
        self.expect_failure(scene("hex.vtk"), "hex.vtk")

    def test_inverted_tetrahedron(self):
        write_vtk(os.path.join(self.d, "inv.vtk"), self.points[:4], [[0, 2, 1, 3]])
        self.expect_failure(scene("inv.vtk"), "inv.vtk", "inverted")

    def test_zero_volume_tetrahedron(self):
        pts = [p[:] for p in self.points[:4]]
        pts[3] = [0.005, 0.005, 0.0]
        write_vtk(os.path.join(self.d, "flat.vtk"), pts, [[0, 1, 2, 3]])
        self.expect_failure(scene("flat.vtk"), "flat.vtk", "degenerate")

    def test_nan_coordinate(self):
        pts = [p[:] for p in self.points[:4]]
        pts[3] = [float("nan"), 0.0, 0.0]
        write_vtk(os.path.join(self.d, "nan.vtk"), pts, [[0, 1, 2, 3]])
        self.expect_failure(scene("nan.vtk"), "nan.vtk")

    def test_poisson_ratio_half(self):
        s = scene(self.good_mesh())
        s["material"]["poisson_ratio"] = 0.5
        self.expect_failure(s, "scene.json", "poisson_ratio")

    def test_unknown_material_law(self):
        s = scene(self.good_mesh())
        s["material"]["law"] = "mooney_rivlin"
        self.expect_failure(s, "scene.json", "law", "mooney_rivlin")

    def test_non_positive_young_modulus(self):
        s = scene(self.good_mesh())
        s["material"]["young_modulus"] = 0.0
        self.expect_failure(s, "scene.json", "young_modulus")

    def test_empty_mesh(self):
        write_vtk(os.path.join(self.d, "empty.vtk"), [], [])
        self.expect_failure(scene("empty.vtk"), "empty.vtk")

    def test_selector_selects_nothing(self):
        s = scene(self.good_mesh())
        s["fixed"] = [{"box": {"min": [5, 5, 5], "max": [6, 6, 6]}}]
        self.expect_failure(s, "fixed[0]", "selects no node")

    def test_unknown_key(self):
        s = scene(self.good_mesh())
        s["gravty"] = [0, 0, 0]
        self.expect_failure(s, "scene.json", "gravty")
        s = scene(self.good_mesh())
        s["material"]["youngs"] = 1.0
        self.expect_failure(s, "material", "youngs")

    def test_obstacle_errors(self):
        s = scene(self.good_mesh(), obstacles=[{"plane": {"point": [0, -1, 0], "normal": [0, 1, 0], "colour": 1}}])
        self.expect_failure(s, "obstacles[0]", "colour")
        s = scene(self.good_mesh(), obstacles=[{"box": {"center": [0, 0, 0], "size": [1, 1, 1],
                                                        "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}}])
        self.expect_failure(s, "obstacles[0]", "impossible box pose")
        s = scene(self.good_mesh(), rigid_bodies=[{"name": "c", "mass": -1, "box": {"center": [0, 1, 0], "size": [1, 1, 1]}}])
        self.expect_failure(s, "rigid_bodies[0]", "mass")
        s = scene(self.good_mesh(), obstacles=[{"plane": {"point": [0, -1, 0], "normal": [0, 1, 0]}, "friction": -0.2}])
        self.expect_failure(s, "obstacles[0]", "friction")
        s = scene(self.good_mesh(), rigid_bodies=[{"name": "c", "mass": 1, "friction": "high",
                                                   "box": {"center": [0, 1, 0], "size": [1, 1, 1]}}])
        self.expect_failure(s, "rigid_bodies[0]", "friction")

    def test_body_that_never_rests(self):
        s = read_json(os.path.join(ARGS.source, "examples", "beam-on-plane-with-cube.json"))
        s["mesh"] = os.path.join(ARGS.source, "examples", "beam.vtu")
        s["rigid_bodies"][0]["box"]["center"] = [0.05, 0.015, 0.045]
        s["solver"] = {"max_iterations": 6}
        path = os.path.join(self.d, "scene.json")
        with open(path, "w") as f:
            json.dump(s, f)
        out = os.path.join(self.d, "out")
        r = run("simulate", path, "--out", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("does not come to rest", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "deformed.vtu")))

    def test_malformed_json(self):
        self.expect_failure('{"mesh": "ok.vtk", ', "scene.json", "invalid JSON")

    def test_unwritable_output(self):
        path = os.path.join(self.d, "scene.json")
        with open(path, "w") as f:
            json.dump(scene(os.path.join(ARGS.source, "examples", "beam.vtu")), f)
        r = run("simulate", path, "--out", "/proc/bcid-out")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("/proc/bcid-out", r.stderr)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
