"""The README's table of bad inputs, run: each row makes its input, runs bcid on it and checks
the exit code, the message (it names the file and the problem) and that no result is left
(exit 1: no output file at all; exit 2: only summary.json, saying converged false).

    /usr/bin/python3 tests/cli/bad_inputs.py --bcid build/bcid --source .             # check
    /usr/bin/python3 tests/cli/bad_inputs.py --bcid build/bcid --source . --markdown  # the table

Rows are data (rows() below): another class of bad input is one more entry. A row marked
`known_gap` is an input the tool does not refuse yet: it is reported in the table with the
reason and not counted, and fails once it is refused (so that the mark is removed)."""
import argparse
import glob
import json
import os
import re
import signal
import shutil
import subprocess
import sys
import tempfile
import time

ARGS = None
SCENE = {
    "mesh": "mesh.vtk",
    "material": {"young_modulus": 5000.0, "poisson_ratio": 0.45, "density": 1000.0},
    "gravity": [0.0, -9.81, 0.0],
    "fixed": [{"box": {"min": [-1, -1, 0], "max": [1, 1, 0]}}],
}
TET = [[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]
MATERIAL = ["--young-modulus", "5000", "--poisson-ratio", "0.45", "--density", "1000"]


def vtk(points, cells, cell_type=10, numbers=None):
    """Legacy ASCII .vtk unstructured grid (cell_type 10 = tetra, 12 = hexahedron)."""
    n = {10: 4, 12: 8}[cell_type]
    lines = ["# vtk DataFile Version 4.2", "test", "ASCII", "DATASET UNSTRUCTURED_GRID",
             f"POINTS {len(points)} double"]
    lines += numbers or [" ".join(repr(float(x)) for x in p) for p in points]
    lines += [f"CELLS {len(cells)} {len(cells) * (n + 1)}"] + [f"{n} " + " ".join(map(str, c)) for c in cells]
    lines += [f"CELL_TYPES {len(cells)}"] + [str(cell_type)] * len(cells)
    return "\n".join(lines) + "\n"


def scene(**changes):
    s = json.loads(json.dumps(SCENE))
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(s.get(key), dict):
            s[key].update(value)
        else:
            s[key] = value
    return json.dumps(s)


def beam_bytes(fraction=1.0):
    with open(os.path.join(ARGS.source, "examples", "beam.vtu"), "rb") as f:
        data = f.read()
    return data[: int(len(data) * fraction)]


def simulate(files, *extra, beam=False):
    """A `bcid simulate scene.json --out out` row over the given files (scene.json, the mesh),
    with a copy of the bundled beam.vtu if `beam`."""
    return {"files": files, "args": ["simulate", "scene.json", "--out", "out", *extra], "beam": beam}


def register(target, *extra, cut_target=None):
    """A `bcid register` row of the bundled beam onto `target` (made in the row's folder; with
    `cut_target`, cut.stl: that fraction of the scenario-1 target's bytes)."""
    return {"files": target, "args": ["register", "--source", "beam.vtu", "--target", *extra, "--out", "out"],
            "beam": True, "cut_target": cut_target}


def msh_bytes(fraction):
    """The first `fraction` of the bundled beam written as an ASCII .msh 4.1 (by meshio, so that
    a build without Gmsh gets the same file)."""
    import meshio
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "beam.msh")
        beam = meshio.read(os.path.join(ARGS.source, "examples", "beam.vtu"))
        meshio.write(path, meshio.Mesh(beam.points, beam.cells), file_format="gmsh", binary=False)
        with open(path, "rb") as f:
            data = f.read()
    return data[: int(len(data) * fraction)]


def beam_scene(**changes):
    with open(os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json")) as f:
        s = json.load(f)
    s["mesh"] = "beam.vtu"
    s.update(changes)
    return json.dumps(s)


def nan_vtu():
    """A binary .vtu of one tetrahedron whose node 3 is (NaN, 0, 0), written by meshio."""
    import meshio
    import numpy as np
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "nan.vtu")
        points = np.array(TET[:3] + [[float("nan"), 0, 0]])
        meshio.write(path, meshio.Mesh(points, [("tetra", np.array([[0, 1, 2, 3]]))]), binary=True)
        with open(path, "rb") as f:
            return f.read()


def xyz(points):
    return "".join(" ".join(map(str, p)) + "\n" for p in points)


def rows():
    """(class of input, row, exit code, strings the message must hold), made when run (they
    read the examples)."""
    return [
        ("missing scene file", {"files": {}, "args": ["simulate", "scene.json", "--out", "out"]}, 1,
         ["scene.json", "cannot open"]),
        ("missing mesh file", simulate({"scene.json": scene(mesh="nothere.vtu")}), 1,
         ["nothere.vtu", "no such file"]),
        ("a folder where a mesh is expected", simulate({"scene.json": scene(mesh="dir.vtu"), "dir.vtu/": ""}), 1,
         ["dir.vtu", "not a regular file"]),
        ("unknown mesh extension", simulate({"scene.json": scene(mesh="mesh.xyz"), "mesh.xyz": vtk(TET, [[0, 1, 2, 3]])}), 1,
         ["mesh.xyz", "extension"]),
        ("empty mesh file (0 bytes)", simulate({"scene.json": scene(mesh="mesh.vtu"), "mesh.vtu": ""}), 1,
         ["mesh.vtu"]),
        ("truncated .vtu (first half)", simulate({"scene.json": scene(mesh="cut.vtu"), "cut.vtu": beam_bytes(0.5)}), 1,
         ["cut.vtu"]),
        ("truncated .vtk (cells cut off)", simulate({"scene.json": scene(), "mesh.vtk": vtk(TET, [[0, 1, 2, 3]])[:-40]}), 1,
         ["mesh.vtk"]),
        ("malformed number in a .vtk", simulate({"scene.json": scene(),
                                                 "mesh.vtk": vtk(TET, [[0, 1, 2, 3]], numbers=["0 0 0", "0.01 0 0", "0 0.0x1 0", "0 0 0.01"])}), 1,
         ["mesh.vtk"]),
        ("NaN coordinate written as text (.vtk)", simulate({"scene.json": scene(), "mesh.vtk": vtk(TET[:3] + [[float("nan"), 0, 0]], [[0, 1, 2, 3]])}), 1,
         ["mesh.vtk", "nan"]),
        ("NaN coordinate in binary (.vtu)", simulate({"scene.json": scene(mesh="nan.vtu"), "nan.vtu": nan_vtu()}), 1,
         ["nan.vtu", "node 3"]),
        ("inverted tetrahedron", simulate({"scene.json": scene(), "mesh.vtk": vtk(TET, [[0, 2, 1, 3]])}), 1,
         ["mesh.vtk", "inverted"]),
        ("every tetrahedron in the other node order (another tool's convention)",
         simulate({"scene.json": scene(), "mesh.vtk": vtk(TET + [[0.01, 0.01, 0.01]], [[0, 2, 1, 3], [1, 3, 2, 4]])}), 1,
         ["mesh.vtk", "all 2 tets are inverted", "swap two nodes of every tet"]),
        ("tetrahedra in mixed node orders",
         simulate({"scene.json": scene(), "mesh.vtk": vtk(TET + [[0.01, 0.01, 0.01]], [[0, 1, 2, 3], [1, 3, 2, 4]])}), 1,
         ["mesh.vtk", "tet 1 is inverted", "1 of the 2 tets in all", "node orders are mixed"]),
        ("a node that no tetrahedron uses",
         simulate({"scene.json": scene(), "mesh.vtk": vtk(TET + [[0.02, 0.02, 0.02]], [[0, 1, 2, 3]])}), 1,
         ["mesh.vtk", "node 4 is not used by any tetrahedron (1 of the 5 nodes are not)"]),
        ("degenerate (zero-volume) tetrahedron", simulate({"scene.json": scene(), "mesh.vtk": vtk(TET[:3] + [[0.005, 0.005, 0]], [[0, 1, 2, 3]])}), 1,
         ["mesh.vtk", "degenerate"]),
        ("tetrahedron with a node index out of range", simulate({"scene.json": scene(), "mesh.vtk": vtk(TET, [[0, 1, 2, 9]])}), 1,
         ["mesh.vtk"]),
        ("empty mesh (no cells)", simulate({"scene.json": scene(), "mesh.vtk": vtk([], [])}), 1,
         ["mesh.vtk"]),
        ("wrong cell type (hexahedra)", simulate({"scene.json": scene(), "mesh.vtk": vtk(
            [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], [list(range(8))], 12)}), 1,
         ["mesh.vtk"]),
        ("truncated .msh (first half)", simulate({"scene.json": scene(mesh="cut.msh"), "cut.msh": msh_bytes(0.5)}), 1,
         ["cut.msh"]),
        ("JSON syntax error", simulate({"scene.json": '{"mesh": "mesh.vtk", '}), 1,
         ["scene.json", "invalid JSON"]),
        ("JSON of the wrong type (a number as a string)", simulate({"scene.json": scene(material={"young_modulus": "soft"})}), 1,
         ["scene.json", "young_modulus", "must be a number"]),
        ("JSON top level not an object", simulate({"scene.json": "[1, 2, 3]"}), 1,
         ["scene.json", "object"]),
        ("unknown JSON key (a typo)", simulate({"scene.json": scene(gravty=[0, 0, 0])}), 1,
         ["scene.json", "unknown key 'gravty'"]),
        ("missing JSON key", simulate({"scene.json": json.dumps({"mesh": "mesh.vtk"})}), 1,
         ["scene.json", "missing key"]),
        ("impossible material (nu = 0.5)", simulate({"scene.json": scene(material={"poisson_ratio": 0.5})}), 1,
         ["scene.json", "poisson_ratio"]),
        ("fixed selector that selects no node", simulate({"scene.json": scene(fixed=[{"box": {"min": [5, 5, 5], "max": [6, 6, 6]}}]),
                                                          "mesh.vtk": vtk(TET, [[0, 1, 2, 3]])}), 1,
         ["fixed[0]", "selects no node"]),
        ("simulation that does not converge", simulate({"scene.json": beam_scene(solver={"max_iterations": 2})}, beam=True), 2,
         ["scene.json", "did not converge"]),
        ("registration target missing", register({}, "none.stl", *MATERIAL), 1,
         ["none.stl"]),
        ("empty target file (0 bytes .stl)", register({"empty.stl": ""}, "empty.stl", *MATERIAL), 1,
         ["empty.stl"]),
        ("truncated binary .stl target (first half)", register({}, "cut.stl", *MATERIAL, cut_target=0.5), 1,
         ["cut.stl", "declares"]),
        ("input limit: a legacy .vtk declaring 100 million tetrahedra",
         simulate({"scene.json": scene(mesh="huge.vtk"),
                   "huge.vtk": "# vtk DataFile Version 4.2\nhuge\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                               "POINTS 4 double\n0 0 0\n0.01 0 0\n0 0.01 0\n0 0 0.01\n"
                               "CELLS 100000000 500000000\n4 0 1 2 3\n"}), 1,
         ["huge.vtk"]),
        ("input limit: a 10 GB mesh file (sparse)", dict(simulate({"scene.json": scene(mesh="huge.vtu")}),
                                                       sparse={"huge.vtu": 10 * 10**9}), 1,
         ["huge.vtu"]),
        ("input limit: a scene nested a million deep", simulate({"scene.json": "[" * 10**6}), 1,
         ["scene.json", "nest"]),
        ("unknown key in a registration config", {"files": {"reg.json": json.dumps(
            {"source": "beam.vtu", "target": "target.stl", "material": {"young_modulus": 5000, "poisson_ratio": 0.45, "density": 1000},
             "contol_points": {"stride": 2}})}, "beam": True, "args": ["register", "reg.json", "--out", "out"]}, 1,
         ["reg.json", "contol_points"]),
        ("registration without a material", register({}, "beam.vtu"), 1,
         ["material"]),
        ("point-cloud target with too few points", register({"few.xyz": xyz(TET)}, "few.xyz", *MATERIAL), 1,
         ["few.xyz", "at least 10"]),
        ("point-cloud target of x y z r g b without a header (colours, not normals)", register(
            {"rgb.xyz": xyz([[0.001 * i, 0.002 * (i % 3), 0.005 * (i % 5), 10 * i, 128, 255 - i] for i in range(12)])},
            "rgb.xyz", *MATERIAL), 1,
         ["rgb.xyz", "line 1: columns 4 to 6 are never negative and not of unit length: colours"]),
        ("point-cloud target with a NaN coordinate", register(
            {"nan.xyz": xyz([[0.001 * i, 0.002 * (i % 3), 0.005 * (i % 5)] for i in range(11)] + [[float("nan"), 0, 0]])},
            "nan.xyz", *MATERIAL), 1,
         ["nan.xyz"]),
        ("target far from the source (no overlap)", register(
            {"far.xyz": xyz([[1 + 0.001 * i, 0.001 * (i % 7), 0.006 * (i % 11)] for i in range(40)])}, "far.xyz", *MATERIAL), 1,
         ["far.xyz", "does not overlap"]),
        ("registration that does not converge", register({}, "target.stl", *MATERIAL, "--max-iterations", "1"), 2,
         ["did not converge"]),
        ("evaluate: meshes with different nodes", {"files": {"tet.vtk": vtk(TET, [[0, 1, 2, 3]])},
                                                   "args": ["evaluate", "--truth", "beam.vtu", "--registered", "tet.vtk", "--out", "out"],
                                                   "beam": True}, 1,
         ["tet.vtk"]),
        ("evaluate: a mesh without the result arrays", {"files": {},
                                                        "args": ["evaluate", "--truth", "beam.vtu", "--registered", "beam.vtu", "--out", "out"],
                                                        "beam": True}, 1,
         ["beam.vtu"]),
        ("scene: nodal force on a node the mesh does not have",
         simulate({"scene.json": scene(nodal_forces={"nodes": [7], "forces": [[0, 0, 1]]}), "mesh.vtk": vtk(TET, [[0, 1, 2, 3]])}), 1,
         ["nodal_forces", "node 7"]),
        ("scene: a start mesh of another organ", simulate({"scene.json": beam_scene(start="tet.vtk"), "tet.vtk": vtk(TET, [[0, 1, 2, 3]])},
                                                        beam=True), 1,
         ["start", "tet.vtk"]),
        ("export: a folder that holds no registration", {"files": {"empty/": ""}, "args": ["export", "empty", "--format", "csv", "-o", "out.csv"]}, 1,
         ["summary.json", "cannot open"]),
        ("several configurations: one without its gravity", {"files": {"reg.json": json.dumps({
            "source": "beam.vtu", "material": {"young_modulus": 5000, "poisson_ratio": 0.45, "density": 1000},
            "configurations": [{"target": "beam.vtu"}]})}, "args": ["register", "reg.json", "--out", "out"], "beam": True}, 1,
         ["configurations[0]", "'gravity' is missing"]),
        ("absolute loads from one configuration", {"files": {"reg.json": json.dumps({
            "source": "beam.vtu", "material": {"young_modulus": 5000, "poisson_ratio": 0.45, "density": 1000},
            "loads": "absolute", "configurations": [{"target": "beam.vtu", "gravity": [0, -9.81, 0]}]})},
            "args": ["register", "reg.json", "--out", "out"], "beam": True}, 1,
         ["reg.json", "at least two configurations"]),
        ("output folder cannot be created (/proc)", {"files": {"scene.json": beam_scene()}, "beam": True,
                                                     "args": ["simulate", "scene.json", "--out", "/proc/bcid-out"]}, 1,
         ["/proc/bcid-out"]),
        ("output folder is an existing file", {"files": {"scene.json": beam_scene(), "out": "a file"}, "beam": True,
                                               "args": ["simulate", "scene.json", "--out", "out"]}, 1,
         ["out", "cannot create the output directory"]),
        ("output file in a missing folder (mesh beam)", {"files": {}, "args": ["mesh", "beam", "-o", "missing/beam.vtu"]}, 1,
         ["missing/beam.vtu", "does not exist"]),
        ("unknown output extension (mesh beam)", {"files": {}, "args": ["mesh", "beam", "-o", "beam.stl"]}, 1,
         ["beam.stl", "extension"]),
        ("disk full after the first result file (a 160 KiB tmpfs: deformed.vtu fits, surface.stl not)",
         {"files": {"scene.json": beam_scene(), "full/": ""}, "beam": True, "mount": "size=160k",
          "args": ["simulate", "scene.json", "--out", "full/out"]}, 1,
         ["full/out/surface.stl", "no space left on the device"]),
        ("read-only output folder (a read-only tmpfs)",
         {"files": {"scene.json": beam_scene(), "full/": ""}, "beam": True, "mount": "ro",
          "args": ["simulate", "scene.json", "--out", "full/out"]}, 1,
         ["full/out", "Read-only file system"]),
        ("a mesh too large for any memory (mesh beam of 10^15 nodes)",
         {"files": {}, "args": ["mesh", "beam", "--nodes", "100000", "100000", "100000", "-o", "big.vtu"]}, 1,
         ["out of memory"]),
        ("disk full while writing (a 40 KiB tmpfs as the output folder)",
         {"files": {"scene.json": beam_scene(), "full/": ""}, "beam": True, "mount": "size=40k",
          "args": ["simulate", "scene.json", "--out", "full/out"]}, 1,
         ["full/out/deformed.vtu", "no space left on the device"]),
        ("killed (SIGKILL) while writing a large .vtu", {"files": {}, "kill_when": ".big.vtu.tmp-*",
                                                         "args": ["mesh", "beam", "--nodes", "60", "60", "60", "-o", "big.vtu"]},
         -signal.SIGKILL, []),
        ("unknown command-line option", {"files": {}, "args": ["simulate", "scene.json", "--out", "out", "--frobnicate"]}, 1,
         ["--frobnicate"]),
        ("command-line value out of range (--threads 0)", {"files": {}, "args": ["--threads", "0", "info", "beam.vtu"]}, 1,
         ["--threads"]),
    ]


def make_files(d, files, with_beam):
    if with_beam:
        shutil.copy(os.path.join(ARGS.source, "examples", "beam.vtu"), os.path.join(d, "beam.vtu"))
        shutil.copy(ARGS.target, os.path.join(d, "target.stl"))
    for name, content in files.items():
        path = os.path.join(d, name)
        if name.endswith("/"):
            os.makedirs(path)
            continue
        with open(path, "wb") as f:
            f.write(content if isinstance(content, bytes) else content.encode())


# Runs bcid with `full` a tmpfs mounted with the row's options (a size, or read-only) in a
# private mount namespace, gone when it ends; then lists what full/out holds on stdout.
MOUNTED = 'mount -t tmpfs -o "$MOUNT_OPTIONS" tmpfs full && "$0" "$@"; rc=$?; ls -A full/out 2>/dev/null; exit $rc'


def run_row(row, d):
    """(exit code, stderr, files left in the output folder) of one row."""
    cmd = [ARGS.bcid, *row["args"]]
    if "kill_when" in row:
        # The test-only pause before the rename keeps a loaded machine from finishing first.
        env = dict(os.environ, BCID_TEST_PAUSE_BEFORE_RENAME=row["args"][-1])
        p = subprocess.Popen(cmd, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
        while not glob.glob(os.path.join(d, row["kill_when"])) and p.poll() is None:
            time.sleep(0.001)
        p.send_signal(signal.SIGKILL)
        _, err = p.communicate()
        final = os.path.join(d, row["args"][-1])
        return p.returncode, err or "(no message: killed)", {row["args"][-1]} if os.path.exists(final) else set()
    if row.get("mount"):
        r = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", MOUNTED, *cmd],
                           capture_output=True, text=True, cwd=d, env=dict(os.environ, MOUNT_OPTIONS=row["mount"]))
        return r.returncode, r.stderr, set(r.stdout.split())
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=d)
    out = os.path.join(d, "out")
    return r.returncode, r.stderr, set(os.listdir(out)) if os.path.isdir(out) else set()


def mounting_possible():
    r = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c",
                        "mount -t tmpfs -o size=40k tmpfs /mnt"], capture_output=True)
    return r.returncode == 0


def check_row(index, row, code, needles, root):
    """(exit code, message, problems) of one row; problems is None when it cannot run here."""
    if row.get("mount") and not mounting_possible():
        return None, "not testable here (needs root and mount namespaces)", None
    d = os.path.join(root, f"row{index:02d}")
    os.makedirs(d)
    make_files(d, row["files"], row.get("beam", False))
    for name, size in row.get("sparse", {}).items():
        with open(os.path.join(d, name), "wb") as f:  # a sparse file: no disk used
            f.truncate(size)
    if row.get("cut_target"):
        with open(ARGS.target, "rb") as f:
            data = f.read()
        with open(os.path.join(d, "cut.stl"), "wb") as f:
            f.write(data[: int(len(data) * row["cut_target"])])
    before = set(os.listdir(d))
    got, stderr, left = run_row(row, d)
    message = stderr.strip().splitlines()[-1] if stderr.strip() else ""
    message = re.sub(r"^\[[0-9:.]+\] ", "", message)  # the log's time stamp: the table stays stable
    problems = []
    if got != code:
        problems.append(f"exit {got}, expected {code}")
    for needle in needles:
        if needle not in stderr:
            problems.append(f"message lacks '{needle}'")
    if code >= 0 and "error" not in message:
        problems.append("no error line")
    if code == 2:
        if left != {"summary.json", ".bcid-outputs.json"}:
            problems.append(f"output folder holds {sorted(left)}")
        else:
            with open(os.path.join(d, "out", "summary.json")) as f:
                if json.load(f).get("converged") is not False:
                    problems.append("summary.json does not say converged false")
    elif left:
        problems.append(f"output left: {sorted(left)}")
    if code == 1 and set(os.listdir(d)) - before - {"out"}:
        problems.append(f"new files {sorted(set(os.listdir(d)) - before)}")
    return got, message, problems


def make_target(root):
    truth = os.path.join(root, "truth")
    r = subprocess.run([ARGS.bcid, "simulate", os.path.join(ARGS.source, "examples", "beam-fixed-both-ends.json"),
                        "--out", truth, "-q"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"the target could not be made: {r.stderr}")
    return os.path.join(truth, "surface.stl")


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--markdown", action="store_true", help="print the README's table")
    ARGS = parser.parse_args()
    ARGS.bcid, ARGS.source = os.path.abspath(ARGS.bcid), os.path.abspath(ARGS.source)
    failures = 0
    table = ["| bad input | command | exit | message |", "|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as root:
        ARGS.target = make_target(root)
        table_rows = rows()
        for index, (name, row, code, needles) in enumerate(table_rows):
            got, message, problems = check_row(index, row, code, needles, root)
            if problems is None:
                status = "skipped"
            elif "known_gap" in row:  # reported, not counted, until fixed; then the mark must go
                if problems:
                    status, problems = "known gap", []
                else:
                    status, problems = "FAILED", ["fixed: remove its known_gap mark"]
            else:
                status = "FAILED: " + "; ".join(problems) if problems else "ok"
            failures += bool(problems)
            if not ARGS.markdown or status != "ok":
                print(f"{status:8} {name}: exit {got}: {message}", file=sys.stderr)
            gap = f" **known gap**: {row['known_gap']}" if status == "known gap" else ""
            table.append(f"| {name} | `bcid {' '.join(row['args'])}` | {got} | `{message.replace('|', '/')}`{gap} |")
    if ARGS.markdown:
        print("\n".join(table))
    print(f"{len(table_rows) - failures} of {len(table_rows)} rows as expected", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
