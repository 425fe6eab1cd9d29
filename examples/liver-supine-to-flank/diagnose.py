#!/usr/bin/python3
"""Where the liver experiment's localisation is lost: the flank configuration registered from
sources and onto targets that remove one degradation at a time, each scored as run.py scores
its result (the share of the identified force magnitude within 1 cm of the nodes that the truth
constrains in the flank scan; for the change of loads, in either scan).

Sources: the truth's own rest mesh (rest.vtu: no change of loads, no prestress, the truth's
nodes) or the supine scan's mesh with the change of loads (what run.py does). Targets: the
flank truth's own boundary (flank_truth/surface.stl: the FE surface itself) or the surface that
`bcid surface` extracts from the flank labels (flank.stl, 2 mm voxels). Needs a finished
`run.py --out DIR`; writes DIR/diagnose/ and DIR/diagnose.json and prints a table.

    /usr/bin/python3 examples/liver-supine-to-flank/diagnose.py [--bcid build/bcid] [--out out/liver-supine-to-flank]
"""
import argparse
import json
import os
import subprocess
import sys

import meshio
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
NEAR = 0.01  # m, as run.py
MATERIAL = ["--young-modulus", "12000", "--poisson-ratio", "0.45", "--density", "1060"]
G_FLANK = ["--gravity", "0", "0", "-9.81"]
G_SUPINE = ["--gravity-source", "0", "-9.81", "0"]


def near_share(registered, truth_points):
    mesh = meshio.read(registered)
    force = np.linalg.norm(mesh.point_data["constraint_force"], axis=1)
    d = np.array([np.linalg.norm(truth_points - p, axis=1).min() for p in mesh.points])
    return float(force[d <= NEAR].sum() / force.sum()), float(force.sum())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "liver-supine-to-flank"))
    args = parser.parse_args()
    path = lambda *p: os.path.join(args.out, *p)
    for needed in ("rest.vtu", "supine.vtu", "flank.stl", os.path.join("flank_truth", "deformed.vtu"),
                   os.path.join("supine_truth", "deformed.vtu")):
        if not os.path.exists(path(needed)):
            sys.exit(f"{path(needed)}: not found (run examples/liver-supine-to-flank/run.py --out {args.out} first)")
    truth = meshio.read(path("flank_truth", "deformed.vtu"))
    supine = meshio.read(path("supine_truth", "deformed.vtu"))
    # The flank's own supports and contacts; for the change of loads, as run.py scores it, every
    # node constrained in either scan (where it is in the flank).
    flank_points = truth.points[truth.point_data["constraint_kind"].ravel() > 0]
    either_points = truth.points[(truth.point_data["constraint_kind"].ravel() > 0) |
                                 (supine.point_data["constraint_kind"].ravel() > 0)]
    true_total = float(np.linalg.norm(truth.point_data["constraint_force"], axis=1).sum())
    cases = [
        ("true rest shape", "the flank truth's own surface", "exact", "rest.vtu", "flank_truth/surface.stl", []),
        ("true rest shape", "the flank truth's own surface", "exact, hold_unmoved 1 um", "rest.vtu",
         "flank_truth/surface.stl", ["--hold-unmoved", "1e-6"]),
        ("true rest shape", "the flank truth's own surface", "regularised (estimated)", "rest.vtu",
         "flank_truth/surface.stl", ["--identification", "regularised"]),
        ("true rest shape", "flank.stl (2 mm labels)", "exact", "rest.vtu", "flank.stl", []),
        ("true rest shape", "flank.stl (2 mm labels)", "regularised, sigma 0.4 mm given", "rest.vtu", "flank.stl",
         ["--identification", "regularised", "--noise-level", "4e-4"]),
        ("true rest shape", "flank.stl (2 mm labels)", "regularised, sigma 1 mm given", "rest.vtu", "flank.stl",
         ["--identification", "regularised", "--noise-level", "1e-3"]),
        ("supine scan, change of loads", "flank.stl (2 mm labels)", "exact (run.py's)", "supine.vtu", "flank.stl",
         G_SUPINE),
    ]
    rows, results = [], []
    for source_name, target_name, identification, source, target, extra in cases:
        out = path("diagnose", f"case{len(results)}")
        r = subprocess.run([args.bcid, "register", "--source", path(source), "--target", path(target), *MATERIAL,
                            *G_FLANK, *extra, "--out", out, "-q"], capture_output=True, text=True)
        if r.returncode != 0:
            rows.append(f"| {source_name} | {target_name} | {identification} | did not converge (exit {r.returncode}) | |")
            results.append({"source": source_name, "target": target_name, "identification": identification,
                            "converged": False})
            print(rows[-1], flush=True)
            continue
        change = source == "supine.vtu"
        share, total = near_share(os.path.join(out, "registered.vtu"), either_points if change else flank_points)
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        rows.append(f"| {source_name} | {target_name} | {identification} | {100 * share:.1f} %"
                    f"{' (of either scan)' if change else ''} | "
                    f"{total:.3g} N{'' if change else f' (truth {true_total:.3g} N)'} |")
        results.append({"source": source_name, "target": target_name, "identification": identification,
                        "converged": True, "force_within_1cm_of_true_contacts": share, "force_sum_N": total,
                        "true_force_sum_N": true_total, "held_unmoved_nodes": summary.get("held_unmoved_nodes", 0)})
        print(rows[-1], flush=True)
    with open(path("diagnose.json"), "w") as f:
        json.dump(results, f, indent=2)
    print("\n".join(["| source | target | identification | force within 1 cm of the true contacts | "
                     "sum of the identified force magnitudes |", "|---|---|---|---|---|", *rows]))


if __name__ == "__main__":
    main()
