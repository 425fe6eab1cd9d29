#!/usr/bin/python3
"""The robustness table of issue 11: registrations that must converge on real organs and on
targets as they come. Makes each truth with `bcid simulate`, degrades its target when the case
asks (scripts/imperfect_target.py; rotations here), registers with `bcid register` and scores
with `bcid evaluate`. Cases:
  a. the SOFA livers held on their lowest 15 % (of the height), no gravity, indented from above
     by a rigid sphere (radius a tenth of the organ) to 20, 30 and 40 % of the local thickness;
     and the organ of issue 11's report, a liver 18 cm long of about 2500 nodes and 11000
     tetrahedra in metres (SOFA's smooth liver surface scaled and meshed by `bcid mesh surface`),
     indented the same way (4.5 to 7.2 cm under the sphere);
  b. liver2 under gravity at E = 100 Pa (held on one side, as in organ_table.py);
  c. the SOFA cylinder bent by 90 degrees (one end held, the other turned and moved);
  e. a liver-like wedge 25 cm long with a thin flap (bench/wedge_liver.py, meshed by `bcid mesh
     surface`), held on its lowest 15 % under gravity at E = 3 kPa: its flap droops by 9 cm; also
     rotated by 120 and 180 degrees (align: its least-squares pose is upside down);
  d. imperfect targets of the paper's scenarios, the livers' indentations, case b and the cylinder: holes,
     flips, duplicates and fins together; the half facing a viewer; the vertices as a point cloud
     with and without normals; rotated by 120 and 180 degrees about an oblique axis (align).
Prints the table and writes it into bench/RESULTS.md. A case that does not converge is reported
as such. Usage:
    bench/robustness_table.py [--bcid build/bcid] [--data ../shared/data] [--out out/robustness]
        [--only SUBSTRING] [--hold-unmoved TOL] [--identification exact|regularised]"""
import argparse
import functools
import json
import os
import subprocess
import sys
import time

import meshio
import numpy as np

from results_block import write_block
from wedge_liver import write_wedge_liver

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MATERIAL = {"poisson_ratio": 0.45, "density": 1000.0}
PATCH_SHARE = 0.15          # the held patch: the lowest share of the organ's height
RADIUS_SHARE = 0.1          # the indenter's radius: a share of the organ's largest extent
ROTATION_AXIS = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)
SOFA_LIVER_LENGTH = 6.5     # cm, liver-smooth.obj's largest extent
FINE_LIVER_LENGTH = 18.0    # cm, the organ of issue 11's report
FINE_LIVER_TETS = 10700     # its tetrahedra, as reported


def run(cmd):
    start = time.perf_counter()
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    return r.returncode, time.perf_counter() - start, r.stderr


def must(cmd):
    rc, t, err = run(cmd)
    if rc != 0:
        sys.exit(f"failed ({rc}): {' '.join(map(str, cmd))}\n{err}")
    return t


def surface_of(path):
    m = meshio.read(path)
    return np.asarray(m.points, dtype=float), np.asarray(m.cells_dict["triangle"], dtype=np.int64)


def ray_hits(points, faces, origin, direction):
    """Distances along the ray to every triangle it crosses (Moeller-Trumbore), sorted."""
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    e1, e2 = b - a, c - a
    h = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-18
    f = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origin - a
    u = f * np.einsum("ij,ij->i", s, h)
    q = np.cross(s, e1)
    v = f * (q @ direction)
    t = f * np.einsum("ij,ij->i", e2, q)
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    return np.sort(t[hit])


def rest_surface(bcid, mesh, unit, base):
    """The mesh's boundary at rest (m), through `bcid simulate` of an unloaded scene."""
    scene = os.path.join(base, "rest.json")
    with open(scene, "w") as f:
        json.dump({"mesh": mesh, "length_unit": unit, "material": {"young_modulus": 1000.0, **MATERIAL},
                   "gravity": [0, 0, 0], "fixed": [{"nodes": [0]}]}, f)
    must([bcid, "simulate", scene, "--out", os.path.join(base, "rest"), "-q"])
    return surface_of(os.path.join(base, "rest", "surface.stl"))


def indentation_scene(bcid, mesh, unit, up, young, share, base):
    """Held on the lowest PATCH_SHARE of the height, pushed down from above the patch's centre by
    a sphere to `share` of the local thickness there; lengths of the scene in metres."""
    points, faces = rest_surface(bcid, mesh, unit, base)
    up = np.asarray(up, dtype=float)
    height = points @ up
    low, high = height.min(), height.max()
    patch = points[height <= low + PATCH_SHARE * (high - low)]
    centre = patch.mean(axis=0)
    start = centre + (high - centre @ up + 1.0) * up
    hits = ray_hits(points, faces, start, -up)
    if len(hits) < 2:
        sys.exit(f"{mesh}: the vertical through the held patch misses the organ")
    top = start - hits[0] * up
    thickness = hits[-1] - hits[0]
    radius = RADIUS_SHARE * (points.max(axis=0) - points.min(axis=0)).max()
    gap = 0.01 * radius
    depth = share * thickness
    scene = {"mesh": mesh, "length_unit": "m", "material": {"young_modulus": young, **MATERIAL},
             "gravity": [0, 0, 0],
             "fixed": [{"half_space": {"point": list(up * (low + PATCH_SHARE * (high - low))), "normal": list(up)}}],
             "obstacles": [{"sphere": {"center": list(top + (radius + gap) * up), "radius": radius},
                            "motion": {"translation": list(-(depth + gap) * up)}}]}
    # A length unit other than m would scale the selectors and obstacles too: the mesh is read
    # in its own unit through a scene of that unit whose numbers are converted back.
    scale = {"m": 1.0, "cm": 100.0, "mm": 1000.0}[unit]
    scene["length_unit"] = unit
    scene["fixed"][0]["half_space"]["point"] = [scale * x for x in scene["fixed"][0]["half_space"]["point"]]
    sphere = scene["obstacles"][0]["sphere"]
    sphere["center"] = [scale * x for x in sphere["center"]]
    sphere["radius"] *= scale
    scene["obstacles"][0]["motion"]["translation"] = [scale * x for x in scene["obstacles"][0]["motion"]["translation"]]
    return scene, {"thickness_m": thickness, "depth_m": depth, "radius_m": radius}


def evaluate(bcid, truth, registered, work, data=None):
    """`bcid evaluate` of the registration in `registered` against the truth folder `truth`, in
    work/evaluation (scored on the data's part where `data` is given): (metrics, summary)."""
    evaluation = os.path.join(work, "evaluation")
    cmd = [bcid, "evaluate", "--truth", os.path.join(truth, "deformed.vtu"),
           "--registered", os.path.join(registered, "registered.vtu"), "--out", evaluation, "-q"]
    if data:
        cmd += ["--data", data]
    must(cmd)
    return (json.load(open(os.path.join(evaluation, "metrics.json"))),
            json.load(open(os.path.join(evaluation, "summary.json"))))


def rotate_file(path, out, angle_deg):
    """The target (surface or .xyz cloud) turned about ROTATION_AXIS through its centroid."""
    a = np.radians(angle_deg)
    k = ROTATION_AXIS
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
    points, faces = surface_of(path)
    c = points.mean(axis=0)
    meshio.write(out, meshio.Mesh((points - c) @ R.T + c, [("triangle", faces)]), binary=True)


def degrade(kind, target, base, view):
    """The target as the case `kind` wants it; returns (path, extra register args, data path)."""
    script = os.path.join(ROOT, "scripts", "imperfect_target.py")
    if kind == "clean":
        return target, [], None
    if kind in ("all", "partial"):
        out = os.path.join(base, f"target_{kind}.stl")
        extra = ["--view", *map(str, view)] if kind == "partial" else []
        must(["/usr/bin/python3", script, kind, target, out, *extra])
        return out, [], out if kind == "partial" else None
    if kind in ("cloud", "cloud-normals"):
        out = os.path.join(base, f"target_{kind}.xyz")
        must(["/usr/bin/python3", script, kind, target, out])
        return out, [], None
    if kind.startswith("rotated"):
        out = os.path.join(base, f"target_{kind}.stl")
        rotate_file(target, out, float(kind[len("rotated "):]))
        return out, ["--align"], None
    sys.exit(f"unknown degradation {kind}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--data", default=os.environ.get("BCID_DATA_DIR", os.path.join(ROOT, "..", "shared", "data")))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "robustness"))
    parser.add_argument("--only", default="", help="run the cases whose name contains this")
    parser.add_argument("--hold-unmoved", type=float, default=0.0,
                        help="bcid register --hold-unmoved TOL (m) on every case it applies to (not the "
                             "aligned or point-cloud targets, which it refuses); its table goes to its own block")
    parser.add_argument("--identification", choices=("exact", "regularised"), default="exact",
                        help="bcid register --identification on every case; with regularised its table goes to "
                             "its own block")
    args = parser.parse_args()
    sofa = os.path.join(args.data, "sofa")
    if not os.path.isdir(sofa):
        sys.exit(f"{sofa}: not found (set --data or BCID_DATA_DIR)")
    bcid = os.path.abspath(args.bcid)
    beam = os.path.join(ROOT, "examples", "beam.vtu")

    # (name, truth scene builder -> (scene dict or example path, gravity, E, source, unit, view))
    truths = {}

    def beam_truth(example):
        def make(base):
            return os.path.join(ROOT, "examples", example), [0, -9.81, 0], 5000.0, beam, "m", (1, 1, 1)
        return make

    def indent_truth(mesh_file, up, share, unit="cm"):
        def make(base):
            mesh = mesh_file() if callable(mesh_file) else os.path.join(sofa, mesh_file)
            scene, _ = indentation_scene(bcid, mesh, unit, up, 3000.0, share, base)
            return scene, [0, 0, 0], 3000.0, mesh, unit, tuple(up)
        return make

    @functools.lru_cache(maxsize=None)
    def fine_liver():
        """The organ of issue 11's report: a liver of about 2500 nodes and 11000 tetrahedra, 18 cm
        long, in metres: SOFA's smooth liver surface scaled to 18 cm and meshed by `bcid mesh
        surface` (CGAL), made once per run."""
        folder = os.path.join(args.out, "liver_18_cm")
        os.makedirs(folder, exist_ok=True)
        smooth = meshio.read(os.path.join(sofa, "liver-smooth.obj"))
        surface = os.path.join(folder, "liver18.stl")
        meshio.write(surface, meshio.Mesh(smooth.points * (0.01 * FINE_LIVER_LENGTH / SOFA_LIVER_LENGTH),
                                          [("triangle", smooth.cells_dict["triangle"])]))
        mesh = os.path.join(folder, "liver18.vtu")
        must([bcid, "mesh", "surface", surface, "-o", mesh, "--target-elements", FINE_LIVER_TETS, "-q"])
        return mesh

    def liver2_soft(base):
        mesh = os.path.join(sofa, "liver2.msh")
        scene = {"mesh": mesh, "length_unit": "cm", "material": {"young_modulus": 100.0, **MATERIAL},
                 "gravity": [0, 0, -9.81], "fixed": [{"half_space": {"point": [0, 0, 0.3], "normal": [0, 0, -1]}}]}
        return scene, [0, 0, -9.81], 100.0, mesh, "cm", (0, 0, 1)

    def cylinder_bent(base):
        mesh = os.path.join(sofa, "cylinder.msh")
        r = 1.0 / (np.pi / 2)  # a quarter circle of the cylinder's length (1 cm)
        scene = {"mesh": mesh, "length_unit": "cm", "material": {"young_modulus": 5000.0, **MATERIAL},
                 "gravity": [0, 0, 0],
                 "fixed": [{"half_space": {"point": [0, 0, 0], "normal": [0, 0, 1]}},
                           {"half_space": {"point": [0, 0, 1], "normal": [0, 0, -1]},
                            "motion": {"rotation": {"axis": [0, 1, 0], "angle_deg": 90, "center": [0, 0, 1]},
                                       "translation": [r, 0, r - 1]}}]}
        return scene, [0, 0, 0], 5000.0, mesh, "cm", (1, 0, 1)

    def wedge_sagging(base):
        """The wedge liver (8350 tetrahedra in metres) held on its lowest PATCH_SHARE of the
        height under gravity at 3 kPa."""
        surface = os.path.join(base, "wedge_liver.stl")
        points = write_wedge_liver(surface)
        mesh = os.path.join(base, "wedge_liver.vtu")
        must([bcid, "mesh", "surface", surface, "-o", mesh, "--target-elements", 8000, "-q"])
        low, high = points[:, 2].min(), points[:, 2].max()
        scene = {"mesh": mesh, "length_unit": "m", "material": {"young_modulus": 3000.0, **MATERIAL},
                 "gravity": [0, 0, -9.81],
                 "fixed": [{"half_space": {"point": [0, 0, low + PATCH_SHARE * (high - low)], "normal": [0, 0, 1]}}]}
        return scene, [0, 0, -9.81], 3000.0, mesh, "m", (0, 0, 1)

    cases = []
    for share in (0.2, 0.3, 0.4):
        cases.append((f"a. liver indented {int(100 * share)} %", indent_truth("liver.msh", (0, 1, 0), share), "clean"))
        cases.append((f"a. liver2 indented {int(100 * share)} %", indent_truth("liver2.msh", (0, 0, 1), share), "clean"))
    for share in (0.2, 0.3, 0.4):
        cases.append((f"a. liver 18 cm indented {int(100 * share)} %",
                      indent_truth(fine_liver, (0, 1, 0), share, "m"), "clean"))
    cases.append(("b. liver2, E 100 Pa, gravity", liver2_soft, "clean"))
    cases.append(("c. cylinder bent 90 deg", cylinder_bent, "clean"))
    imperfect = [("scenario 1", beam_truth("beam-fixed-both-ends.json")),
                 ("scenario 2", beam_truth("beam-on-plane-with-cube.json")),
                 ("liver indented 30 %", indent_truth("liver.msh", (0, 1, 0), 0.3)),
                 ("liver2 indented 30 %", indent_truth("liver2.msh", (0, 0, 1), 0.3)),
                 ("liver 18 cm indented 30 %", indent_truth(fine_liver, (0, 1, 0), 0.3, "m")),
                 ("liver2, E 100 Pa, gravity", liver2_soft),
                 ("cylinder bent 90 deg", cylinder_bent)]
    for name, make in imperfect:
        for kind in ("clean", "all", "partial", "cloud", "cloud-normals", "rotated 120", "rotated 180"):
            if kind == "clean" and not name.startswith("scenario"):
                continue  # already in a and c
            cases.append((f"d. {name}: {kind}", make, kind))
    cases.append(("e. wedge liver 25 cm, E 3 kPa, gravity", wedge_sagging, "clean"))
    for kind in ("rotated 120", "rotated 180"):
        cases.append((f"e. wedge liver 25 cm, E 3 kPa, gravity: {kind}", wedge_sagging, kind))

    lines = [
        "| case | converged | iterations (approach stages, attempts) | mean / max control distance | "
        "mean von Mises error | localisation P / R | force within 5 % of size of the true nodes | "
        "balance: global / worst region | wall time |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    results = {}
    for name, make, kind in cases:
        if args.only and args.only not in name:
            continue
        truth_name = name.split(": ")[0][3:]
        base = os.path.join(args.out, "".join(ch if ch.isalnum() else "_" for ch in truth_name))
        os.makedirs(base, exist_ok=True)
        if truth_name not in truths:
            scene, gravity, young, source, unit, view = make(base)
            if isinstance(scene, dict):
                path = os.path.join(base, "scene.json")
                with open(path, "w") as f:
                    json.dump(scene, f, indent=1)
                scene = path
            truth = os.path.join(base, "truth")
            must([bcid, "simulate", scene, "--out", truth, "-q"])
            truths[truth_name] = (truth, gravity, young, source, unit, view)
        truth, gravity, young, source, unit, view = truths[truth_name]
        work = os.path.join(base, "".join(ch if ch.isalnum() else "_" for ch in kind))
        os.makedirs(work, exist_ok=True)
        target, extra, data = degrade(kind, os.path.join(truth, "surface.stl"), work, view)
        if args.hold_unmoved > 0.0:
            if "--align" in extra or "cloud" in kind:
                continue  # refused with hold_unmoved: one frame and a surface are its premises
            extra = [*extra, "--hold-unmoved", str(args.hold_unmoved)]
        if args.identification != "exact":
            extra = [*extra, "--identification", args.identification]
        reg = os.path.join(work, "registered")
        rc, t_reg, err = run([bcid, "register", "--source", source, "--source-length-unit", unit,
                              "--target", target, "--target-length-unit", "m",
                              "--young-modulus", young, "--poisson-ratio", MATERIAL["poisson_ratio"],
                              "--density", MATERIAL["density"], "--gravity", *gravity, *extra,
                              "--out", reg, "-q"])
        summary = json.load(open(os.path.join(reg, "summary.json")))
        if rc != 0:
            lines.append(f"| {name} | **no** (exit {rc}: {summary.get('message', err.strip()[-200:])}) | "
                         f"{summary.get('iterations', '')} | | | | | | {t_reg:.2f} s |")
            results[name] = {"converged": False, "time_s": t_reg}
            print(lines[-1], flush=True)
            continue
        m, e = evaluate(bcid, truth, reg, work, data)
        vm, f = m["von_mises_rel_error"], m["forces"]
        a = summary.get("approach", {})
        results[name] = {"converged": True, "time_s": t_reg, "von_mises_mean": vm["mean"],
                         "precision": f["localisation"]["precision"], "recall": f["localisation"]["recall"],
                         "near_fraction": e["force_fraction_near_truth"],
                         "global_balance": e["global_balance_rel_error"],
                         "region_balance": e["region_balance_worst_rel_error"],
                         "mean_distance": summary["mean_control_point_distance_m"]}
        lines.append(
            f"| {name} | yes | {summary['iterations']} ({a.get('stages', '')}, {a.get('attempts', '')}) | "
            f"{summary['mean_control_point_distance_m']:.1e} / {summary['max_control_point_distance_m']:.1e} m | "
            f"{100 * vm['mean']:.2f} % | {f['localisation']['precision']:.2f} / {f['localisation']['recall']:.2f} | "
            f"{100 * e['force_fraction_near_truth']:.1f} % | "
            f"{100 * e['global_balance_rel_error']:.2g} % / {100 * e['region_balance_worst_rel_error']:.3g} % | "
            f"{t_reg:.2f} s |")
        print(lines[-1], flush=True)
    table = "\n".join(lines)
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    suffix = ", regularised" if args.identification == "regularised" else ""
    if not args.only and args.hold_unmoved > 0.0:
        write_block(f"robustness table, hold_unmoved{suffix}", f"Robustness with hold_unmoved{suffix} "
                    f"(bench/robustness_table.py --hold-unmoved{' --identification regularised' if suffix else ''})", table)
    elif not args.only and suffix:
        write_block("robustness table, regularised", "Robustness with the regularised identification "
                    "(bench/robustness_table.py --identification regularised)", table)
    elif not args.only:
        write_block("robustness table", "Robustness: organs, large deformations, targets as they come "
                    "(bench/robustness_table.py)", table)
    print(table)


if __name__ == "__main__":
    main()
