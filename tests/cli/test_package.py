"""The tool as a package: --version names the back-ends and the licence, exit codes as
documented for every error (parse errors too), the README's annotated configurations run as
they are written (comments allowed), summary.json records the run's inputs, and progress in
text and JSON lines."""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = None


def read_json(path):
    with open(path) as f:
        return json.load(f)


def run(*args, cwd=None):
    return subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True, cwd=cwd)


def readme_blocks():
    """The README's indented JSON blocks (four spaces, from '{' to '}')."""
    with open(os.path.join(ARGS.source, "README.md")) as f:
        lines = f.read().splitlines()
    blocks, current = [], None
    for line in lines:
        if current is None and line == "    {":
            current = [line[4:]]
        elif current is not None:
            current.append(line[4:])
            if line == "    }":
                blocks.append("\n".join(current) + "\n")
                current = None
    return blocks


class Version(unittest.TestCase):
    def test_names_back_ends_and_the_licence_they_make(self):
        r = run("--version")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stdout.splitlines()
        self.assertRegex(lines[0], r"^bcid \d+\.\d+\.\d+$")
        licence = next(l for l in lines if l.startswith("licence of this build: "))
        backends = [l.strip() for l in lines[lines.index("back-ends:") + 1:]]
        self.assertTrue(any(b.startswith("sparse Cholesky: ") for b in backends), backends)
        self.assertTrue(any(b.startswith(".msh I/O: ") for b in backends), backends)
        self.assertTrue(any(re.match(r"mesh and surface I/O: VTK \(STL and OBJ: module libbcid_vtk_geometry.so, loaded on first use\) 9\.", b) for b in backends), backends)
        gpl = [b for b in backends if "(GPL-" in b]
        cgal = any("CGAL Mesh_3" in b for b in backends)
        if gpl:
            # CGAL's GPL-3.0-or-later makes the combined work GPL-3.0-or-later.
            self.assertIn("GPL-3.0-or-later" if cgal else "GPL-2.0-or-later", licence)
            self.assertIn("combined work", licence)
            self.assertIn("-DBCID_WITH_CHOLMOD=OFF -DBCID_WITH_GMSH=OFF -DBCID_WITH_CGAL=OFF", licence)
        else:
            self.assertTrue(licence.startswith("licence of this build: BSD-3-Clause"), licence)
        cholmod = any("CHOLMOD" in b for b in backends)
        gmsh = any("Gmsh SDK" in b for b in backends)
        self.assertEqual(bool(gpl), cholmod or gmsh or cgal)


def loaded_libraries(*args, cwd=None):
    """The shared objects the dynamic loader initialises while bcid runs `args` (LD_DEBUG=libs),
    and the run."""
    env = dict(os.environ, LD_DEBUG="libs")
    r = subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True, cwd=cwd, env=env)
    return set(re.findall(r"calling init: (\S+)", r.stderr)), r


class StartUp(unittest.TestCase):
    """Libraries only some commands need load on first use (the Gmsh, VTK geometry and ITK
    modules)."""

    HEAVY = ("libvtkIOGeometry", "libvtkRenderingCore", "libvtkIOImage", "libgmsh", "libbcid_", "libITK", "libitk")

    def test_version_loads_none_of_the_modules_libraries(self):
        libs, r = loaded_libraries("--version")
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        self.assertTrue(any("libvtkIOXML" in l for l in libs), sorted(libs))  # the check sees loads
        heavy = sorted(l for l in libs if any(h in os.path.basename(l) for h in self.HEAVY))
        self.assertEqual(heavy, [])

    def test_an_stl_target_loads_the_vtk_geometry_module(self):
        with tempfile.TemporaryDirectory() as tmp:
            stl = os.path.join(tmp, "target.stl")
            with open(stl, "w") as f:  # a single triangle: read, then refused as a target
                f.write("solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
                        "   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n")
            beam = os.path.join(tmp, "beam.vtu")
            self.assertEqual(run("mesh", "beam", "--nodes", 3, 3, 4, "-o", beam).returncode, 0)
            libs, r = loaded_libraries("register", "--source", beam, "--target", stl, "--out",
                                       os.path.join(tmp, "out"), "--quiet", "--young-modulus", 1e4,
                                       "--poisson-ratio", 0.3, "--density", 1000)
            self.assertEqual(r.returncode, 1)
            self.assertIn("target.stl: 3 points, too few to register onto", r.stderr)
            self.assertTrue(any(os.path.basename(l) == "libbcid_vtk_geometry.so" for l in libs), sorted(libs))
            self.assertTrue(any("libvtkIOGeometry" in l for l in libs), sorted(libs))
            self.assertNotIn("was not found", r.stderr)
            self.assertFalse(any("libITK" in l for l in libs), sorted(libs))

    def test_an_image_loads_the_itk_module(self):
        with tempfile.TemporaryDirectory() as tmp:
            image = os.path.join(tmp, "labels.nrrd")
            with open(image, "wb") as f:  # 2 x 2 x 2 labels, one voxel of label 1
                f.write(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: 1 1 1\n"
                        b"encoding: raw\n\n" + bytes([1, 0, 0, 0, 0, 0, 0, 0]))
            libs, r = loaded_libraries("dice", image, image, "--label", 1, "--json")
            self.assertEqual(r.returncode, 0, r.stderr[-2000:])
            self.assertEqual(json.loads(r.stdout)["dice"], 1.0)
            self.assertTrue(any(os.path.basename(l) == "libbcid_itk.so" for l in libs), sorted(libs))
            self.assertTrue(any("libITKIONRRD" in l for l in libs), sorted(libs))


class ExitCodes(unittest.TestCase):
    """OPTIONS.md: 0 success, 1 bad input or arguments, 2 a solve that does not converge."""

    def test_parse_errors_exit_1_with_a_message(self):
        cases = [
            (),                                             # no command
            ("frobnicate",),                                # unknown command
            ("info",),                                      # missing positional
            ("info", "x.vtu", "--no-such-flag"),            # unknown flag
            ("info", "x.vtu", "--length-unit", "inch"),     # value outside its set
            ("simulate", "scene.json"),                     # missing required --out
            ("--threads", "0", "info", "x.vtu"),            # out of range
            ("register", "--out", "o", "--gravity", "1", "2"),  # too few values
            ("--progress", "xml", "info", "x.vtu"),
        ]
        for args in cases:
            r = run(*args)
            self.assertEqual(r.returncode, 1, (args, r.returncode, r.stderr))
            self.assertIn("bcid: error: ", r.stderr, args)
            self.assertIn("bcid --help", r.stderr, args)

    def test_help_and_version_exit_0(self):
        for args in (("--help",), ("register", "--help"), ("--version",)):
            r = run(*args)
            self.assertEqual(r.returncode, 0, (args, r.stderr))


class Report(unittest.TestCase):
    """bcid report's bad inputs (the page itself is tested in a browser: tests/report)."""

    def test_a_missing_folder_is_named(self):
        with tempfile.TemporaryDirectory() as d:
            r = run("report", os.path.join(d, "nothere"), "-o", os.path.join(d, "r.html"))
            self.assertEqual(r.returncode, 1)
            self.assertIn(os.path.join(d, "nothere", "summary.json"), r.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "r.html")))

    def test_a_registration_that_did_not_converge_has_no_report(self):
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            r = run("register", "--source", os.path.join(ARGS.source, "examples", "beam.vtu"),
                    "--target", os.path.join(truth, "surface.stl"), "--young-modulus", 5000, "--poisson-ratio",
                    0.45, "--density", 1000, "--gravity", 0, -9.81, 0, "--max-iterations", 1,
                    "--out", os.path.join(d, "reg"), "--report", "-q")
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "reg", "report.html")))
            r = run("report", os.path.join(d, "reg"), "-o", os.path.join(d, "r.html"))
            self.assertEqual(r.returncode, 1)
            self.assertIn("did not converge", r.stderr)


class ReadmeConfigs(unittest.TestCase):
    """The README's annotated scene and registration config, comments and all."""

    def test_the_blocks_are_there_and_annotated(self):
        blocks = readme_blocks()
        self.assertGreaterEqual(len(blocks), 2)
        self.assertTrue(all("//" in b for b in blocks[:2]))

    def test_the_annotated_scene_runs(self):
        scene = next(b for b in readme_blocks() if '"mesh"' in b)
        with tempfile.TemporaryDirectory() as d:
            shutil.copy(os.path.join(ARGS.source, "examples", "beam.vtu"), os.path.join(d, "beam.vtu"))
            with open(os.path.join(d, "scene.json"), "w") as f:
                f.write(scene)
            r = run("simulate", "scene.json", "--out", "out", "-q", cwd=d)
            # Parsed and solved: 0, or 2 if this busy scene's solve stopped at its cap; never 1.
            self.assertIn(r.returncode, (0, 2), r.stderr)
            s = read_json(os.path.join(d, "out", "summary.json"))
            self.assertEqual(s["run"]["command_line"][1:], ["simulate", "scene.json", "--out", "out", "-q"])

    def test_the_annotated_registration_config_runs(self):
        config = next(b for b in readme_blocks() if '"source"' in b)
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            r = run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"), "--out", truth, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            shutil.copy(os.path.join(ARGS.source, "examples", "beam.vtu"), os.path.join(d, "beam.vtu"))
            shutil.copy(os.path.join(truth, "surface.stl"), os.path.join(d, "surface.stl"))
            with open(os.path.join(d, "config.json"), "w") as f:
                f.write(config)
            r = run("register", "config.json", "--out", "reg", "-q", cwd=d)
            self.assertEqual(r.returncode, 0, r.stderr)
            s = read_json(os.path.join(d, "reg", "summary.json"))
            self.assertTrue(s["converged"])
            self.assertEqual(s["options"]["control_stride"], 1)
            self.assertEqual(s["options"]["sharp_features"], {"rule": "face_normals", "angle_deg": 45})
            self.assertEqual(s["options"]["regions"]["kind_fraction"], 0.9)
            self.assertEqual(s["options"]["solver"]["max_iterations"], 50)


class Summary(unittest.TestCase):
    def test_register_records_its_inputs(self):
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            self.assertEqual(run("simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                                 "--out", truth, "-q").returncode, 0)
            args = ["register", "--source", os.path.join(ARGS.source, "examples", "beam.vtu"),
                    "--target", os.path.join(truth, "surface.stl"), "--young-modulus", "5000",
                    "--poisson-ratio", "0.45", "--density", "1000", "--gravity", "0", "-9.81", "0",
                    "--control-stride", "2", "--out", os.path.join(d, "reg"), "-q", "--threads", "1"]
            r = run(*args)
            self.assertEqual(r.returncode, 0, r.stderr)
            s = read_json(os.path.join(d, "reg", "summary.json"))
            self.assertEqual(s["run"]["command_line"][1:], args)
            self.assertEqual(s["run"]["threads"], 1)
            self.assertEqual(s["run"]["working_directory"], os.getcwd())
            version = run("--version").stdout.splitlines()
            self.assertEqual("bcid " + s["run"]["bcid_version"], version[0])
            self.assertIn(s["run"]["licence"], version[1])
            listed = [l.strip().split(": ")[0] for l in version[version.index("back-ends:") + 1:]]
            self.assertEqual([b["role"] for b in s["run"]["backends"]], listed)
            self.assertEqual(s["material"], {"law": "corotational", "young_modulus_Pa": 5000.0,
                                             "poisson_ratio": 0.45, "density_kg_m3": 1000.0})
            self.assertEqual(s["gravity_m_s2"], [0.0, -9.81, 0.0])
            self.assertEqual(s["source"], args[2])
            self.assertEqual(s["target"], args[4])
            self.assertEqual(s["options"]["control_stride"], 2)
            self.assertEqual(s["options"]["method"], "constraint")


class Progress(unittest.TestCase):
    def scene(self, d):
        truth = os.path.join(d, "truth")
        return ["simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"), "--out", truth]

    def test_text_shows_elapsed_time_and_the_iteration_out_of_its_cap(self):
        with tempfile.TemporaryDirectory() as d:
            r = run(*self.scene(d))
            self.assertEqual(r.returncode, 0, r.stderr)
            newton = [l for l in r.stderr.splitlines() if " newton " in l]
            self.assertTrue(newton, r.stderr)
            for line in newton:
                self.assertRegex(line, r"^\[\+\d+\.\d{3} s\] info newton +\d+/50: residual ")

    def test_json_lines_for_scripts(self):
        with tempfile.TemporaryDirectory() as d:
            r = run("--progress", "json", *self.scene(d))
            self.assertEqual(r.returncode, 0, r.stderr)
            lines = [json.loads(l) for l in r.stderr.splitlines()]  # every line is JSON
            events = [l for l in lines if l.get("event") == "newton"]
            self.assertTrue(events)
            self.assertTrue(events[-1]["converged"])
            for e in events:
                self.assertEqual(e["max_iterations"], 50)
                self.assertLessEqual(e["iteration"], e["max_iterations"])
                for key in ("residual_N", "relative_residual", "violation_m", "elapsed_s"):
                    self.assertIsInstance(e[key], (int, float))
            times = [l["elapsed_s"] for l in lines]
            self.assertEqual(times, sorted(times))
            self.assertTrue(any(l.get("level") == "info" and "message" in l for l in lines))
            # Errors too, as JSON.
            r = run("--progress", "json", "simulate", os.path.join(d, "missing.json"), "--out", os.path.join(d, "x"))
            self.assertEqual(r.returncode, 1)
            last = json.loads(r.stderr.splitlines()[-1])
            self.assertEqual(last["level"], "error")
            self.assertIn("missing.json", last["message"])


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
