#!/usr/bin/python3
"""Registration on real organ meshes: the SOFA livers of ../shared/data/sofa (coarse, irregular
surfaces, unlike the paper's beam). Each case holds the liver on one side (a half-space of fixed
nodes) under gravity, makes the truth with `bcid simulate`, registers the rest mesh onto the
truth's surface.stl with `bcid register` and scores it with `bcid evaluate`. Prints the table and
writes it into bench/RESULTS.md between the markers below. A case that does not converge is
reported as such, not skipped. Usage:
    bench/organ_table.py [--bcid build/bcid] [--data ../shared/data] [--out out/organ_table]"""
import argparse
import json
import os
import subprocess
import sys
import time

from results_block import write_block
from study import score

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (name, mesh file, E (Pa), gravity (m/s^2), fixed half-space point and normal (cm), target
# re-triangulated 1-to-4 by scripts/subdivide_surface.py)
CASES = [
    ("liver, E 3 kPa", "liver.msh", 3000.0, [0, -9.81, 0], [0, 4.6, 0], [0, -1, 0], False),
    ("liver2, E 1 kPa", "liver2.msh", 1000.0, [0, 0, -9.81], [0, 0, 0.3], [0, 0, -1], False),
    ("liver2, E 300 Pa", "liver2.msh", 300.0, [0, 0, -9.81], [0, 0, 0.3], [0, 0, -1], False),
    ("liver2, E 100 Pa", "liver2.msh", 100.0, [0, 0, -9.81], [0, 0, 0.3], [0, 0, -1], False),
    ("liver, E 3 kPa, target split 1-to-4", "liver.msh", 3000.0, [0, -9.81, 0], [0, 4.6, 0], [0, -1, 0], True),
    ("liver2, E 300 Pa, target split 1-to-4", "liver2.msh", 300.0, [0, 0, -9.81], [0, 0, 0.3], [0, 0, -1], True),
]


def run(cmd):
    start = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    return r.returncode, time.perf_counter() - start, r.stderr


def run_case(bcid, data, out, case, config):
    """One case of CASES: its truth by `bcid simulate`, the registration with the registration
    JSON `config` (or None: the defaults) and its evaluation. Returns a dict: name, truth and
    registration summaries, rc and wall times, and the evaluation's metrics (None if the
    registration failed)."""
    name, mesh_file, young, gravity, point, normal, split = case
    mesh = os.path.abspath(os.path.join(data, "sofa", mesh_file))
    if not os.path.exists(mesh):
        sys.exit(f"{mesh}: not found (set --data or BCID_DATA_DIR)")
    base = os.path.join(out, f"{mesh_file.split('.')[0]}_E{int(young)}{'_split' if split else ''}")
    os.makedirs(base, exist_ok=True)
    material = {"young_modulus": young, "poisson_ratio": 0.45, "density": 1000.0}
    scene = os.path.join(base, "scene.json")
    with open(scene, "w") as f:
        json.dump({"mesh": mesh, "length_unit": "cm", "material": material, "gravity": gravity,
                   "fixed": [{"half_space": {"point": point, "normal": normal}}]}, f, indent=1)
    truth, reg, ev = (os.path.join(base, d) for d in ("truth", "registered", "evaluation"))
    rc, t_direct, err = run([bcid, "simulate", scene, "--out", truth, "-q"])
    if rc != 0:
        sys.exit(f"{name}: the direct run failed ({rc}):\n{err}")
    target = os.path.join(truth, "surface.stl")
    if split:
        fine = os.path.join(truth, "surface_split.stl")
        r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "subdivide_surface.py"), target, fine],
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{name}: subdividing the target failed:\n{r.stderr}")
        target = fine
    rc, t_reg, err = run([bcid, "register", *([os.path.abspath(config)] if config else []), "--source", mesh,
                          "--source-length-unit", "cm", "--target", target,
                          "--young-modulus", str(young), "--poisson-ratio", "0.45",
                          "--density", "1000", "--gravity", *map(str, gravity),
                          "--out", reg, "-q"])
    t = json.load(open(os.path.join(truth, "summary.json")))
    s = json.load(open(os.path.join(reg, "summary.json")))
    metrics = score(bcid, truth, reg, ev)[1] if rc == 0 else None
    return {"name": name, "truth": t, "summary": s, "rc": rc, "t_direct": t_direct, "t_reg": t_reg,
            "metrics": metrics}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--data", default=os.environ.get("BCID_DATA_DIR", os.path.join(ROOT, "..", "shared", "data")))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "organ_table"))
    parser.add_argument("--config", help="registration JSON passed to every `bcid register` (for example "
                                         "{\"identification\": \"regularised\"}); its table goes to its own block")
    args = parser.parse_args()
    lines = [
        "| case | nodes / tetrahedra | max sag | converged | median / mean von Mises error | "
        "localisation P / R | resultant error | mean / max control distance | "
        "potential energy, registered vs truth | direct / registration wall time |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for case in CASES:
        c = run_case(args.bcid, args.data, args.out, case, args.config)
        name, t, s, rc, t_direct, t_reg = c["name"], c["truth"], c["summary"], c["rc"], c["t_direct"], c["t_reg"]
        size = f"{t['nodes']} / {t['elements']}"
        sag = f"{1000 * t['max_displacement_m']:.2f} mm"
        if rc != 0:
            lines.append(f"| {name} | {size} | {sag} | **no** (exit {rc}: {s.get('message', '')}) | | | | | | "
                         f"{t_direct:.2f} s / {t_reg:.2f} s |")
            continue
        m = c["metrics"]
        vm, f = m["von_mises_rel_error"], m["forces"]
        lines.append(
            f"| {name} | {size} | {sag} | yes, {s['iterations']} it | {100 * vm['median']:.1f} % / {100 * vm['mean']:.1f} % | "
            f"{f['localisation']['precision']:.2f} / {f['localisation']['recall']:.2f} | "
            f"{f['resultant_rel_error']:.1e} | {s['mean_control_point_distance_m']:.1e} m / "
            f"{s['max_control_point_distance_m']:.1e} m | {s['potential_energy_J']:.4g} J vs "
            f"{t['potential_energy_J']:.4g} J | {t_direct:.2f} s / {t_reg:.2f} s |")
    table = "\n".join(lines)
    print(table)
    if args.config:
        name = os.path.splitext(os.path.basename(args.config))[0]
        write_block(f"organ table, {name}", f"Real organ meshes with {name} (bench/organ_table.py --config)", table)
    else:
        write_block("organ table", "Real organ meshes (bench/organ_table.py)", table)


if __name__ == "__main__":
    main()
