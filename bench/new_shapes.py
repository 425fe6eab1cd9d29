#!/usr/bin/python3
"""Organ shapes that none of the other tables has, run as the robustness table runs its cases:
a kidney (11 cm, bean-shaped, with a hilum dent) and a crescent (12 cm, a spleen-like curved
body), each made here from a subdivided icosahedron, meshed by `bcid mesh surface` (about 6000
tetrahedra), then
  - held on its lowest 15 % (of the height) with no gravity and indented from above by a ball
    (radius a tenth of the organ) to 20, 30 and 40 % of the local thickness, and
  - held on its first 15 % along x under gravity at E = 3 kPa and 300 Pa (it sags),
each truth made with `bcid simulate`, registered with `bcid register` onto its surface as it is,
with defects, half of it, as a point cloud with and without normals, and turned by 120 degrees,
and scored with `bcid evaluate`. Prints the table and writes it into bench/RESULTS.md.
Usage:
    bench/new_shapes.py [--bcid build/bcid] [--out out/new_shapes] [--only SUBSTRING]"""
import argparse
import json
import os
import subprocess
import sys
import time

import meshio
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import robustness_table as rt  # noqa: E402  (its scenes, degradations and scoring)
from icosphere import icosphere  # noqa: E402
from results_block import write_block  # noqa: E402
KINDS = ("clean", "all", "partial", "cloud", "cloud-normals", "rotated 120")


def write_shapes(base):
    """kidney.stl and crescent.stl (m) in `base`."""
    v, f = icosphere(4)
    x, y, z = v.T
    # Kidney: an ellipsoid of 5.5 x 3 x 2.5 cm half-axes bent into a bean, dented on its +y side.
    X, Y, Z = 5.5 * x, 3.0 * y - 0.08 * (5.5 * x) ** 2 + 1.2, 2.5 * z
    dent = 1 - 0.45 * np.exp(-((X / 1.8) ** 2 + (Z / 1.4) ** 2)) * np.clip(y, 0, None)
    Y = np.where(y > 0, Y * dent, Y)
    meshio.write(os.path.join(base, "kidney.stl"), meshio.Mesh(0.01 * np.c_[X, Y, Z], [("triangle", f)]))
    # Crescent: 6 x 2 x 4 cm half-axes, bent strongly about z.
    X, Y, Z = 6.0 * x, 2.0 * y + 0.12 * (6.0 * x) ** 2 - 2.0, 4.0 * z
    meshio.write(os.path.join(base, "crescent.stl"), meshio.Mesh(0.01 * np.c_[X, Y, Z], [("triangle", f)]))


def run(cmd):
    start = time.perf_counter()
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    return r.returncode, time.perf_counter() - start, r.stderr


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "new_shapes"))
    parser.add_argument("--only", default="", help="run the cases whose name contains this")
    args = parser.parse_args()
    bcid = args.bcid
    os.makedirs(args.out, exist_ok=True)
    write_shapes(args.out)
    lines = ["| case | truth | converged | iterations | mean control distance | mean von Mises error | "
             "localisation P / R | force within 5 % of size of the true nodes | wall time |",
             "|---|---|---|---|---|---|---|---|---|"]
    for shape in ("kidney", "crescent"):
        mesh = os.path.join(args.out, f"{shape}.vtu")
        rc, _, err = run([bcid, "mesh", "surface", os.path.join(args.out, f"{shape}.stl"), "-o", mesh,
                          "--target-elements", 6000, "-q"])
        if rc != 0:
            sys.exit(f"bcid mesh surface {shape}: {err}")
        cases = [(f"{shape} indented {int(100 * s)} %", "indent", s) for s in (0.2, 0.3, 0.4)]
        cases += [(f"{shape} sagging, E {e:g} Pa", "sag", e) for e in (3000.0, 300.0)]
        for name, what, p in cases:
            if args.only and args.only not in name:
                continue
            base = os.path.join(args.out, "".join(c if c.isalnum() else "_" for c in name))
            os.makedirs(base, exist_ok=True)
            if what == "indent":
                scene, _ = rt.indentation_scene(bcid, mesh, "m", (0, 0, 1), 3000.0, p, base)
                gravity, young = [0, 0, 0], 3000.0
            else:
                points = meshio.read(mesh).points
                low, high = points[:, 0].min(), points[:, 0].max()
                scene = {"mesh": mesh, "length_unit": "m", "material": {"young_modulus": p, **rt.MATERIAL},
                         "gravity": [0, 0, -9.81],
                         "fixed": [{"half_space": {"point": [low + rt.PATCH_SHARE * (high - low), 0, 0],
                                                   "normal": [-1, 0, 0]}}]}
                gravity, young = [0, 0, -9.81], p
            path = os.path.join(base, "scene.json")
            with open(path, "w") as f:
                json.dump(scene, f, indent=1)
            truth = os.path.join(base, "truth")
            rc, t_truth, err = run([bcid, "simulate", path, "--out", truth, "-q"])
            if rc != 0:
                message = json.load(open(os.path.join(truth, "summary.json"))).get("message", err.strip())
                lines.append(f"| {name} | **no** ({t_truth:.0f} s, exit {rc}: {message[:240]}) | | | | | | | |")
                print(lines[-1], flush=True)
                continue
            # A co-rotational truth may converge with elements passed through zero volume (under
            # a deep indenter): its shape is then not a physical one, and the column says so.
            inverted = json.load(open(os.path.join(truth, "summary.json"))).get("inverted_elements", 0)
            truth_cell = f"{t_truth:.0f} s" + (f", **{inverted} inverted**" if inverted else "")
            for kind in KINDS:
                work = os.path.join(base, "".join(c if c.isalnum() else "_" for c in kind))
                os.makedirs(work, exist_ok=True)
                target, extra, data = rt.degrade(kind, os.path.join(truth, "surface.stl"), work, (0, 0, 1))
                reg = os.path.join(work, "registered")
                rc, t_reg, err = run([bcid, "register", "--source", mesh, "--target", target,
                                      "--young-modulus", young, "--poisson-ratio", rt.MATERIAL["poisson_ratio"],
                                      "--density", rt.MATERIAL["density"], "--gravity", *gravity, *extra,
                                      "--out", reg, "-q"])
                summary = json.load(open(os.path.join(reg, "summary.json")))
                if rc != 0:
                    lines.append(f"| {name}: {kind} | {truth_cell} | **no** (exit {rc}: "
                                 f"{summary.get('message', err.strip())[:160]}) | {summary.get('iterations', '')} "
                                 f"| | | | | {t_reg:.2f} s |")
                    print(lines[-1], flush=True)
                    continue
                m, e = rt.evaluate(bcid, truth, reg, work, data)
                f = m["forces"]["localisation"]
                lines.append(f"| {name}: {kind} | {truth_cell} | yes | {summary['iterations']} | "
                             f"{summary['mean_control_point_distance_m']:.1e} m | "
                             f"{100 * m['von_mises_rel_error']['mean']:.2f} % | {f['precision']:.2f} / {f['recall']:.2f} | "
                             f"{100 * e['force_fraction_near_truth']:.1f} % | {t_reg:.2f} s |")
                print(lines[-1], flush=True)
    table = "\n".join(lines)
    if not args.only:
        write_block("new shapes table", "Organ shapes of no other table (bench/new_shapes.py)", table)
    print(table)


if __name__ == "__main__":
    main()
