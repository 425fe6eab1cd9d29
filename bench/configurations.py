#!/usr/bin/env python3
"""Several configurations (README, Several configurations): the rest shape and each
configuration's absolute boundary forces from three loaded configurations, against the truth.

The truth (bcid simulate, from the rest shape): the paper's beam held on one end face in all
three configurations, gravity turned by 0, 90 and 180 degrees about the long axis, and in the
first a plane under the free end that it rests on. The source is the first configuration's
deformed mesh (a loaded scan, no rest shape known); the targets are the three deformed
surfaces. bcid register with loads: absolute estimates the rest shape and the forces; each
configuration is then compared with its truth (bcid evaluate).

    /usr/bin/python3 bench/configurations.py --bcid build/bcid [--out out/configurations] [--young 500000]
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

GRAVITY = {"0deg": [0.0, -9.81, 0.0], "90deg": [-9.81, 0.0, 0.0], "180deg": [0.0, 9.81, 0.0]}


def run(bcid, *args, check=True):
    r = subprocess.run([bcid, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        sys.exit(f"bcid {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stderr}")
    return r


def truth(bcid, source_dir, out, young):
    """The three configurations simulated from the rest shape; returns their folders."""
    import meshio
    mesh = os.path.join(source_dir, "examples", "beam.vtu")
    folders = {}
    for i, (name, g) in enumerate(GRAVITY.items()):
        scene = {
            "mesh": mesh,
            "material": {"young_modulus": young, "poisson_ratio": 0.45, "density": 1000.0},
            "gravity": g,
            "fixed": [{"box": {"min": [-1, -1, -1e-9], "max": [1, 1, 1e-9]}}],
            "solver": {"max_iterations": 50, "relative_tolerance": 1e-10},
        }
        if i == 0:  # a plane under the free end
            scene["obstacles"] = [{"plane": {"point": [0, -0.0015, 0], "normal": [0, 1, 0]}}]
        path = os.path.join(out, f"truth-{name}.json")
        with open(path, "w") as f:
            json.dump(scene, f)
        folders[name] = os.path.join(out, f"truth-{name}")
        run(bcid, "simulate", path, "--out", folders[name], "-q")
    first = meshio.read(os.path.join(folders["0deg"], "deformed.vtu"))
    meshio.write(os.path.join(out, "source.vtu"), meshio.Mesh(first.points, first.cells))
    return folders


def case(bcid, source_dir, out, young):
    import meshio
    os.makedirs(out, exist_ok=True)
    folders = truth(bcid, source_dir, out, young)
    config = {
        "source": "source.vtu",
        "material": {"young_modulus": young, "poisson_ratio": 0.45, "density": 1000.0},
        "loads": "absolute",
        "configurations": [{"name": n, "target": os.path.join(folders[n], "surface.vtu"), "gravity": g}
                           for n, g in GRAVITY.items()],
    }
    with open(os.path.join(out, "configurations.json"), "w") as f:
        json.dump(config, f, indent=2)
    reg = os.path.join(out, "registered")
    run(bcid, "register", os.path.join(out, "configurations.json"), "--out", reg, "-q")
    with open(os.path.join(reg, "summary.json")) as f:
        summary = json.load(f)
    rest_true = meshio.read(os.path.join(source_dir, "examples", "beam.vtu")).points
    rest = meshio.read(os.path.join(reg, "rest.vtu")).points
    shapes = {n: meshio.read(os.path.join(folders[n], "deformed.vtu")).points for n in GRAVITY}
    between = max(np.linalg.norm(shapes[a] - shapes[b], axis=1).max() for a in GRAVITY for b in GRAVITY)
    row = {"E_Pa": young, "largest_displacement_between_configurations_m": float(between),
           "rest_error_max_m": float(np.linalg.norm(rest - rest_true, axis=1).max()),
           "source_to_rest_max_m": float(np.linalg.norm(shapes["0deg"] - rest_true, axis=1).max()),
           "rest_iterations": summary["absolute"]["rest_iterations"], "configurations": {}}
    row["rest_error_fraction"] = row["rest_error_max_m"] / between
    fixed_true = np.abs(rest_true[:, 2]) < 1e-9
    for c in summary["configurations"]:
        name = c["name"]
        ev = os.path.join(out, f"evaluation-{name}")
        run(bcid, "evaluate", "--truth", os.path.join(folders[name], "deformed.vtu"), "--registered",
            os.path.join(reg, name, "registered.vtu"), "--out", ev, "-q")
        with open(os.path.join(ev, "summary.json")) as f:
            e = json.load(f)
        registered = meshio.read(os.path.join(reg, name, "registered.vtu"))
        force = np.linalg.norm(registered.point_data["constraint_force"], axis=1)
        row["configurations"][name] = {
            "converged": c["converged"],
            "balance_rel_error": c["balance_rel_error"],
            "precision": e["localisation_precision"], "recall": e["localisation_recall"],
            "force_on_fixed_patch": float(force[fixed_true].sum() / force.sum()),
            "fixed_patch_found": bool((force[fixed_true] >= 0.05 * force.max()).mean() > 0.5),
        }
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bcid", default="build/bcid")
    parser.add_argument("--source", default=os.path.join(os.path.dirname(__file__), ".."))
    parser.add_argument("--out", default="out/configurations")
    parser.add_argument("--young", type=float, nargs="*", default=[500000.0])
    args = parser.parse_args()
    rows = [case(args.bcid, args.source, os.path.join(args.out, f"E{int(e)}"), e) for e in args.young]
    print(json.dumps(rows, indent=2))
    with open(os.path.join(args.out, "table.json"), "w") as f:
        json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
