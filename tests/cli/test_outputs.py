"""Output folders of the bcid tool: reruns never mix two runs, a killed or failed run leaves
nothing that passes for a result, and outputs are bit-identical run to run and for 1 and 2
threads. Run with /usr/bin/python3 (numpy, meshio)."""
import argparse
import glob
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

from sofa_data import sofa_liver_vtu

ARGS = None
MANIFEST = ".bcid-outputs.json"
SIMULATE_FILES = {"deformed.vtu", "surface.stl", "surface.vtu", "summary.json"}
REGISTER_FILES = {"registered.vtu", "control_points.vtu", "boundary_conditions.json", "summary.json"}
EVALUATE_FILES = {"metrics.json", "summary.json"}
# Keys of summary.json that legitimately differ between runs of the same inputs.
# "run": the record of the run itself (command line, working directory, thread count).
VOLATILE_KEYS = {"wall_time_s", "threads", "run"}
KILL_TIMEOUT_S = 60
MATERIAL = ["--young-modulus", "5000", "--poisson-ratio", "0.45", "--density", "1000",
            "--gravity", "0", "-9.81", "0"]


def example(name):
    return os.path.join(ARGS.source, "examples", name)


def run(*args, cwd=None, env=None):
    return subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True, cwd=cwd, env=env)


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def read_json(path):
    with open(path) as f:
        return json.load(f)


def files(d):
    return set(os.listdir(d)) if os.path.isdir(d) else set()


def scene_file(d, base, **changes):
    s = read_json(example(base))
    s["mesh"] = example(s["mesh"])
    s.update(changes)
    path = os.path.join(d, "scene.json")
    with open(path, "w") as f:
        json.dump(s, f)
    return path


def simulate_and_register(d, out_truth, out_reg):
    """The paper's scenario 1: the truth, then the registration onto its surface."""
    r = run("simulate", example("beam-fixed-both-ends.json"), "--out", out_truth, "-q")
    assert r.returncode == 0, r.stderr
    r = run("register", "--source", example("beam.vtu"), "--target", os.path.join(out_truth, "surface.stl"),
            *MATERIAL, "--out", out_reg, "-q")
    assert r.returncode == 0, r.stderr


class Reruns(unittest.TestCase):
    def test_rerun_over_a_different_command_leaves_no_old_file(self):
        with tempfile.TemporaryDirectory() as d:
            truth, out = os.path.join(d, "truth"), os.path.join(d, "out")
            simulate_and_register(d, truth, out)
            r = run("evaluate", "--truth", os.path.join(truth, "deformed.vtu"), "--registered",
                    os.path.join(out, "registered.vtu"), "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            # registered.vtu was evaluate's input: kept; the rest of register's outputs went.
            self.assertEqual(files(out), EVALUATE_FILES | {"registered.vtu", MANIFEST})
            with open(os.path.join(out, "notes.txt"), "w") as f:
                f.write("a file bcid did not write\n")
            r = run("simulate", example("beam-fixed-both-ends.json"), "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(files(out), SIMULATE_FILES | {"notes.txt", MANIFEST})
            s = read_json(os.path.join(out, "summary.json"))
            self.assertEqual(set(s["outputs"]), SIMULATE_FILES - {"summary.json"})
            manifest = read_json(os.path.join(out, MANIFEST))
            self.assertEqual(set(manifest["files"]), SIMULATE_FILES)

    def test_inputs_in_the_output_folder_are_kept(self):
        with tempfile.TemporaryDirectory() as d:
            truth = os.path.join(d, "truth")
            r = run("simulate", example("beam-fixed-both-ends.json"), "--out", truth, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            target = os.path.join(truth, "surface.stl")
            before = read_bytes(target)
            r = run("register", "--source", example("beam.vtu"), "--target", target, *MATERIAL,
                    "--out", truth, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(read_bytes(target), before)
            self.assertEqual(files(truth), REGISTER_FILES | {"surface.stl", MANIFEST})

    def test_non_convergence_after_a_result_leaves_only_its_summary(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "out")
            r = run("simulate", example("beam-fixed-both-ends.json"), "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            r = run("simulate", scene_file(d, "beam-fixed-both-ends.json", solver={"max_iterations": 2}),
                    "--out", out, "-q")
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertEqual(files(out), {"summary.json", MANIFEST})
            s = read_json(os.path.join(out, "summary.json"))
            self.assertFalse(s["converged"])
            self.assertEqual(s["outputs"], [])

    def test_registration_that_does_not_converge_leaves_only_its_summary(self):
        with tempfile.TemporaryDirectory() as d:
            truth, out = os.path.join(d, "truth"), os.path.join(d, "out")
            simulate_and_register(d, truth, out)
            r = run("register", "--source", example("beam.vtu"), "--target", os.path.join(truth, "surface.stl"),
                    *MATERIAL, "--max-iterations", "1", "--out", out, "-q")
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("did not converge", r.stderr)
            self.assertEqual(files(out), {"summary.json", MANIFEST})
            self.assertFalse(read_json(os.path.join(out, "summary.json"))["converged"])

    def test_manifest_never_reaches_outside_the_folder(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "out")
            os.makedirs(out)
            victim = os.path.join(d, "victim.txt")
            for path in (victim, os.path.join(out, "mine.txt")):
                with open(path, "w") as f:
                    f.write("keep\n")
            with open(os.path.join(out, MANIFEST), "w") as f:
                json.dump({"files": ["../victim.txt", victim, "", ".", ".."]}, f)
            r = run("simulate", example("beam-fixed-both-ends.json"), "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(os.path.exists(victim))
            self.assertEqual(files(out), SIMULATE_FILES | {"mine.txt", MANIFEST})
            with open(os.path.join(out, MANIFEST), "w") as f:
                f.write("{not json")  # a damaged manifest records nothing; the command's own files go
            r = run("simulate", scene_file(d, "beam-fixed-both-ends.json", solver={"max_iterations": 2}),
                    "--out", out, "-q")
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertEqual(files(out), {"summary.json", "mine.txt", MANIFEST})

    def test_scene_name_that_is_not_utf8_still_gives_a_summary(self):
        with tempfile.TemporaryDirectory() as d:
            scene = scene_file(d, "beam-fixed-both-ends.json")
            odd = os.path.join(d, "sc\udcffene.json")  # the byte 0xff in the name
            os.rename(scene, odd)
            out = os.path.join(d, "out")
            r = run("simulate", odd, "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(files(out), SIMULATE_FILES | {MANIFEST})
            self.assertTrue(read_json(os.path.join(out, "summary.json"))["scene"].endswith("sc\ufffdene.json"))

    def test_bad_input_after_a_result_leaves_no_result(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "out")
            r = run("simulate", example("beam-fixed-both-ends.json"), "--out", out, "-q")
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(out, "notes.txt"), "w") as f:
                f.write("mine\n")
            bad = scene_file(d, "beam-fixed-both-ends.json",
                             material={"young_modulus": -1.0, "poisson_ratio": 0.45, "density": 1000.0})
            r = run("simulate", bad, "--out", out, "-q")
            self.assertEqual(r.returncode, 1)
            self.assertIn("young_modulus", r.stderr)
            self.assertEqual(files(out), {"notes.txt"})


class Killed(unittest.TestCase):
    """SIGKILL in the middle of writing: nothing under a final name passes for a result."""

    def kill_when(self, args, predicate, env=None):
        p = subprocess.Popen([ARGS.bcid, *map(str, args)], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, env=env)
        deadline = time.monotonic() + KILL_TIMEOUT_S
        try:
            while not predicate():
                self.assertIsNone(p.poll(), "the run ended before it could be killed")
                self.assertLess(time.monotonic(), deadline, "the awaited write never started")
                time.sleep(0.002)
        finally:
            p.send_signal(signal.SIGKILL)
            p.wait()
        self.assertEqual(p.returncode, -signal.SIGKILL)

    def test_killed_while_writing_a_large_vtu(self):
        """A real write of 216 000 nodes and 1.23 M tets (7.6 MB), killed as soon as its temporary
        appears: the earlier file of that name is intact and the rerun removes the dead
        temporary."""
        import meshio
        with tempfile.TemporaryDirectory() as d:
            big = os.path.join(d, "big.vtu")
            self.assertEqual(run("mesh", "beam", "-o", big).returncode, 0)
            before = read_bytes(big)
            pattern = os.path.join(d, ".big.vtu.tmp-*")
            # The pause only makes sure the run cannot finish before the kill on a loaded
            # machine; the kill lands while VTK writes (the temporary appears when it opens).
            self.kill_when(["mesh", "beam", "--nodes", 60, 60, 60, "-o", big],
                           lambda: glob.glob(pattern),
                           env=dict(os.environ, BCID_TEST_PAUSE_BEFORE_RENAME="big.vtu"))
            self.assertEqual(read_bytes(big), before)
            left = glob.glob(pattern)
            self.assertEqual(len(left), 1)  # hidden, and not the final name
            r = run("mesh", "beam", "--nodes", 20, 20, 20, "-o", big)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(glob.glob(pattern), [])
            self.assertEqual(len(meshio.read(big).points), 8000)

    def test_killed_before_the_rename_of_deformed_vtu_or_summary(self):
        """With the test-only hook BCID_TEST_PAUSE_BEFORE_RENAME the run stops between a
        complete temporary and its rename; killed there, over a folder holding an earlier run."""
        for name, finals in (("deformed.vtu", set()), ("summary.json", SIMULATE_FILES - {"summary.json"})):
            with tempfile.TemporaryDirectory() as d:
                truth, out = os.path.join(d, "truth"), os.path.join(d, "out")
                simulate_and_register(d, truth, out)
                env = dict(os.environ, BCID_TEST_PAUSE_BEFORE_RENAME=name)
                pattern = os.path.join(out, f".{name}.tmp-*")
                self.kill_when(["simulate", example("beam-fixed-both-ends.json"), "--out", out, "-q"],
                               lambda: glob.glob(pattern), env=env)
                visible = {f for f in files(out) if not f.startswith(".")}
                self.assertEqual(visible, finals, name)  # no summary.json, nothing of before
                r = run("simulate", example("beam-fixed-both-ends.json"), "--out", out, "-q")
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(files(out), SIMULATE_FILES | {MANIFEST}, name)


def comparable(path):
    """A file's bytes, or for JSON its content without the keys that may differ."""
    if path.endswith(".json"):
        j = read_json(path)
        if isinstance(j, dict):
            for k in VOLATILE_KEYS:
                j.pop(k, None)
        return json.dumps(j, sort_keys=True)
    return read_bytes(path)


class Determinism(unittest.TestCase):
    """Every output file identical byte for byte (summary.json without wall time and thread
    count) over two runs with --threads 2 and one with --threads 1; on scenario 1 also with
    CHOLMOD's OpenMP threads let loose (OMP_THREAD_LIMIT=4 instead of the launcher's 1)."""

    def chain(self, d, threads, steps, env=None):
        root = os.path.join(d, f"run{len(os.listdir(d))}")
        os.makedirs(root)
        for args in steps:
            r = run("--threads", threads, *args, cwd=root, env=env)
            self.assertEqual(r.returncode, 0, f"{args}: {r.stderr}")
        out = {}
        for folder, _, names in os.walk(root):
            for n in names:
                p = os.path.join(folder, n)
                out[os.path.relpath(p, root)] = comparable(p)
        return out

    def check(self, steps, openmp=False):
        with tempfile.TemporaryDirectory() as d:
            runs = [self.chain(d, t, steps) for t in (2, 2, 1)]
            if openmp:
                env = dict(os.environ, OMP_THREAD_LIMIT="4", OMP_NUM_THREADS="4")
                runs.append(self.chain(d, 2, steps, env))
            self.assertGreaterEqual(len(runs[0]), 4 * len(steps))
            for other in runs[1:]:
                self.assertEqual(sorted(other), sorted(runs[0]))
                for name in runs[0]:
                    self.assertTrue(other[name] == runs[0][name], f"{name} differs")

    @staticmethod
    def beam_steps(scene):
        """The truth of a scene of the beam, the registration onto its surface, the evaluation."""
        return [
            ["simulate", example(scene), "--out", "truth", "-q"],
            ["register", "--source", example("beam.vtu"), "--target", "truth/surface.stl", *MATERIAL,
             "--out", "registered", "-q"],
            ["evaluate", "--truth", "truth/deformed.vtu", "--registered", "registered/registered.vtu",
             "--out", "evaluation", "-q"],
        ]

    def test_scenario_one(self):
        self.check(self.beam_steps("beam-fixed-both-ends.json"), openmp=True)

    def test_scenario_two(self):
        self.check(self.beam_steps("beam-on-plane-with-cube.json"))

    def test_scenario_two_with_friction(self):
        """Contacts with Coulomb friction: the Gauss-Seidel sweeps and the active set."""
        self.check([["simulate", example("beam-on-plane-with-cube-friction.json"), "--out", "truth", "-q"]])

    def test_liver_with_rigid_alignment(self):
        with tempfile.TemporaryDirectory() as s:
            liver = sofa_liver_vtu(self, ARGS.source, s)  # a .vtu: the build without Gmsh runs it too
            scene = os.path.join(s, "liver.json")
            with open(scene, "w") as f:
                json.dump({"mesh": liver, "length_unit": "cm",
                           "material": {"young_modulus": 3000.0, "poisson_ratio": 0.45, "density": 1000.0},
                           "gravity": [0, -9.81, 0],
                           "fixed": [{"half_space": {"point": [0, 4.6, 0], "normal": [0, -1, 0]}}]}, f)
            self.check([
                ["simulate", scene, "--out", "truth", "-q"],
                ["register", "--source", liver, "--source-length-unit", "cm", "--target", "truth/surface.stl",
                 "--young-modulus", "3000", "--poisson-ratio", "0.45", "--density", "1000",
                 "--gravity", "0", "-9.81", "0", "--align", "--out", "registered", "-q"],
                ["evaluate", "--truth", "truth/deformed.vtu", "--registered", "registered/registered.vtu",
                 "--out", "evaluation", "-q"],
            ])


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    ARGS.bcid, ARGS.source = os.path.abspath(ARGS.bcid), os.path.abspath(ARGS.source)
    unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
