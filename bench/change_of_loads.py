#!/usr/bin/env python3
"""The change of loads (README, The change of loads): the error of taking a loaded source as the
reference configuration, on the paper's beam where the truth is known.

For each Young's modulus: the beam (both ends fixed) is simulated under the source's gravity
(g_s, 'supine') and under the target's (g_t, turned by 90 degrees about the long axis, 'flank')
from its rest shape. The supine shape is then the source: registered onto the flank surface with
gravity g_t and gravity_source g_s (bcid register), and simulated forward from it under g_t - g_s
with the same fixed ends (the approximation alone, no registration). Both are compared with the
truth: the flank shape and the change of the boundary forces F_t - F_s.

    /usr/bin/python3 bench/change_of_loads.py --bcid build/bcid [--out out/change_of_loads]
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np


def run(bcid, *args):
    r = subprocess.run([bcid, *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"bcid {' '.join(map(str, args))} failed:\n{r.stderr}")


def case(bcid, source_dir, out, young):
    import meshio
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(source_dir, "examples", "beam-fixed-both-ends.json")) as f:
        scene = json.load(f)
    scene["mesh"] = os.path.join(source_dir, "examples", "beam.vtu")
    scene["material"]["young_modulus"] = young
    g_s, g_t = np.array([0.0, -9.81, 0.0]), np.array([-9.81, 0.0, 0.0])
    for name, g in (("supine", g_s), ("flank", g_t)):
        scene["gravity"] = g.tolist()
        with open(os.path.join(out, f"{name}.json"), "w") as f:
            json.dump(scene, f)
        run(bcid, "simulate", os.path.join(out, f"{name}.json"), "--out", os.path.join(out, name), "-q")
    supine = meshio.read(os.path.join(out, "supine", "deformed.vtu"))
    flank = meshio.read(os.path.join(out, "flank", "deformed.vtu"))
    meshio.write(os.path.join(out, "source.vtu"), meshio.Mesh(supine.points, supine.cells))
    # The approximation alone: forward from the loaded source under the change of gravity.
    scene["mesh"] = os.path.join(out, "source.vtu")
    scene["gravity"] = (g_t - g_s).tolist()
    with open(os.path.join(out, "change.json"), "w") as f:
        json.dump(scene, f)
    run(bcid, "simulate", os.path.join(out, "change.json"), "--out", os.path.join(out, "forward"), "-q")
    forward = meshio.read(os.path.join(out, "forward", "deformed.vtu"))
    # The registration from the loaded source.
    run(bcid, "register", "--source", os.path.join(out, "source.vtu"), "--target",
        os.path.join(out, "flank", "surface.stl"), "--young-modulus", young, "--poisson-ratio", 0.45,
        "--density", 1000, "--gravity", *g_t, "--gravity-source", *g_s, "--out", os.path.join(out, "registered"), "-q")
    registered = meshio.read(os.path.join(out, "registered", "registered.vtu"))
    with open(os.path.join(out, "registered", "summary.json")) as f:
        summary = json.load(f)
    truth = flank.point_data["constraint_force"] - supine.point_data["constraint_force"]
    ends = (supine.points[:, 2] < 0.002) | (supine.points[:, 2] > 0.058)
    sag = np.linalg.norm(flank.point_data["displacement"], axis=1).max()
    row = {"E_Pa": young, "sag_m": sag}
    for name, mesh in (("forward", forward), ("registered", registered)):
        f = mesh.point_data["constraint_force"]
        row[name] = {
            "position_error_max_m": float(np.linalg.norm(mesh.points - flank.points, axis=1).max()),
            "position_error_mean_m": float(np.linalg.norm(mesh.points - flank.points, axis=1).mean()),
            "force_l1_rel_error": float(np.linalg.norm(f - truth, axis=1).sum() / np.linalg.norm(truth, axis=1).sum()),
            "force_near_ends": float(np.linalg.norm(f[ends], axis=1).sum() / np.linalg.norm(f, axis=1).sum()),
            "balance_rel_error": float(np.linalg.norm(f.sum(axis=0) - truth.sum(axis=0)) / np.linalg.norm(truth.sum(axis=0))),
        }
    row["registered"]["converged"] = summary["converged"]
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bcid", default="build/bcid")
    parser.add_argument("--source", default=os.path.join(os.path.dirname(__file__), ".."))
    parser.add_argument("--out", default="out/change_of_loads")
    parser.add_argument("--young", type=float, nargs="*", default=[5000.0, 20000.0, 50000.0, 200000.0])
    args = parser.parse_args()
    # The scenes written under --out name their files relative to themselves: an absolute --out
    # keeps a relative one (the default) from being taken twice.
    args.out = os.path.abspath(args.out)
    rows = [case(args.bcid, args.source, os.path.join(args.out, f"E{int(e)}"), e) for e in args.young]
    print("| E (kPa) | sag of the flank shape (mm) | forward: position error max / mean (mm) | forward: nodal force error (L1) | "
          "registered: position error max / mean (mm) | registered: nodal force error (L1) | registered: force within 2 mm of the ends | registered: balance error |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        fw, rg = r["forward"], r["registered"]
        print(f"| {r['E_Pa'] / 1e3:g} | {1e3 * r['sag_m']:.3g} | {1e3 * fw['position_error_max_m']:.3g} / {1e3 * fw['position_error_mean_m']:.3g} | "
              f"{100 * fw['force_l1_rel_error']:.3g} % | {1e3 * rg['position_error_max_m']:.3g} / {1e3 * rg['position_error_mean_m']:.3g} | "
              f"{100 * rg['force_l1_rel_error']:.3g} % | {100 * rg['force_near_ends']:.3g} % | {100 * rg['balance_rel_error']:.2g} % |")
    with open(os.path.join(args.out, "table.json"), "w") as f:
        json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
