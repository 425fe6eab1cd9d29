#!/usr/bin/python3
"""Issue 14's floors, every one with a single registration configuration (a registration JSON,
by default bench/configs/hold_unmoved_regularised_plateau_p05.json): model error between two
material laws, noise of 10 and 50 um on scenario 1's target, the clean scenarios 1 and 2, each
law onto its own target, and the organ table's livers against the exact rows. Every run goes
through the CLI (`bcid simulate`, `bcid register CONFIG`, `bcid evaluate`), as
bench/regularised_table.py and bench/organ_table.py make theirs. Prints a table of floor,
figure and verdict and writes it into bench/RESULTS.md. About three minutes.
Usage: bench/one_configuration.py [--config JSON] [--bcid build/bcid] [--data ../shared/data] [--out DIR]"""
import argparse
import json
import os

import meshio
import numpy as np

import organ_table
import regularised_table as rt
from results_block import write_block

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAWS = {"corotational": "co-rotational", "stvk": "St. Venant-Kirchhoff", "neo_hookean": "neo-Hookean"}


def face_shear_errors(truth, reg):
    """|F_y(face) - F_y,true(face)| / |F_y,true(face)| for the beam's end faces z = 0 and z = L."""
    t = meshio.read(os.path.join(truth, "deformed.vtu"))
    r = meshio.read(os.path.join(reg, "registered.vtu"))
    rest = t.points - t.point_data["displacement"]
    length = rest[:, 2].max()
    errors = []
    for z in (0.0, length):
        face = np.abs(rest[:, 2] - z) < 1e-9
        true_force = t.point_data["constraint_force"][face, 1].sum()
        errors.append(abs(r.point_data["constraint_force"][face, 1].sum() - true_force) / abs(true_force))
    return errors


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--config", default=os.path.join(ROOT, "bench", "configs",
                                                         "hold_unmoved_regularised_plateau_p05.json"))
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--data", default=os.environ.get("BCID_DATA_DIR", os.path.join(ROOT, "..", "shared", "data")))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "one_configuration"))
    args = parser.parse_args()
    config = os.path.abspath(args.config)
    bcid, out = args.bcid, args.out
    with open(os.path.join(rt.EXAMPLES, "beam-fixed-both-ends.json")) as f:
        s1 = json.load(f)
    with open(os.path.join(rt.EXAMPLES, "beam-on-plane-with-cube.json")) as f:
        s2 = json.load(f)
    rows, verdicts = [], []

    def add(floor, case, figure, met):
        rows.append(f"| {floor} | {case} | {figure} | {'met' if met else '**not met**'} |")
        verdicts.append(met)
        print(rows[-1], flush=True)

    def registered(truth, target, scene, name, cfg, near=None):
        reg = os.path.join(out, name)
        summary = rt.register(bcid, target, scene, reg, [], cfg)
        return summary, rt.evaluate(bcid, truth, reg, near), reg

    # Model error: scenario 1 at 20 kPa made by one law, registered with the other.
    for made, model in (("stvk", "corotational"), ("corotational", "stvk")):
        scene = json.loads(json.dumps(s1))
        scene["material"].update(young_modulus=20000.0, law=made)
        truth = os.path.join(out, f"truth_{made}")
        rt.simulate(bcid, scene, truth)
        scene["material"]["law"] = model
        _, m, _ = registered(truth, os.path.join(truth, "surface.stl"), scene, f"law_{made}_{model}", config,
                             rt.NEAR_2MM)
        near = m["forces"]["near_truth"]["force_fraction"]
        balance = m["forces"]["global_balance"]["rel_error"]
        add(">= 95 % of the force within 2 mm of the fixed nodes, balance 1 %",
            f"{LAWS[made]} target, {LAWS[model]} model", f"{100 * near:.1f} %, balance {balance:.1e}",
            near >= 0.95 and balance <= 0.01)

    # Noise on scenario 1's target (numpy seed 0, as bench/regularised_table.py).
    truth1 = os.path.join(out, "truth_s1")
    rt.simulate(bcid, s1, truth1)
    surface = meshio.read(os.path.join(truth1, "surface.stl"))
    for sigma in (1e-5, 5e-5):
        noisy = meshio.Mesh(surface.points + np.random.default_rng(0).normal(0.0, sigma, surface.points.shape),
                            surface.cells)
        target = os.path.join(out, f"target_{sigma:g}.stl")
        meshio.write(target, noisy)
        s, m, _ = registered(truth1, target, s1, f"s1_{sigma:g}", config)
        loc, vm = m["forces"]["localisation"], m["von_mises_rel_error"]
        held = f", {s['held_unmoved_nodes']} nodes held"
        if sigma == 1e-5:
            add("precision and recall >= 0.9, max von Mises error <= 25 %", "scenario 1, 10 um of noise",
                f"{loc['precision']:.2f} / {loc['recall']:.2f}, max {100 * vm['max']:.1f} %{held}",
                loc["precision"] >= 0.9 and loc["recall"] >= 0.9 and vm["max"] <= 0.25)
        else:
            add("precision >= 0.8", "scenario 1, 50 um of noise", f"{loc['precision']:.2f}{held}",
                loc["precision"] >= 0.8)

    # Clean scenario 1: the error and each fixed face's shear reaction.
    s, m, reg = registered(truth1, os.path.join(truth1, "surface.stl"), s1, "s1_clean", config)
    vm = m["von_mises_rel_error"]
    shear = face_shear_errors(truth1, reg)
    add("mean <= 0.5 %, max <= 10 %, each fixed face's shear within 10 %", "scenario 1, clean",
        f"{100 * vm['mean']:.2g} % / {100 * vm['max']:.2g} %, shear {100 * shear[0]:.2g} % and {100 * shear[1]:.2g} %",
        vm["mean"] <= 0.005 and vm["max"] <= 0.10 and max(shear) <= 0.10)

    # Scenario 2: no worse than the exact rows.
    truth2 = os.path.join(out, "truth_s2")
    rt.simulate(bcid, s2, truth2)
    target2 = os.path.join(truth2, "surface.stl")
    _, m, _ = registered(truth2, target2, s2, "s2", config)
    _, e, _ = registered(truth2, target2, s2, "s2_exact", None)
    vm, vm_e = m["von_mises_rel_error"], e["von_mises_rel_error"]
    loc, loc_e = m["forces"]["localisation"], e["forces"]["localisation"]
    add("no worse than the exact rows", "scenario 2, clean",
        f"{100 * vm['mean']:.2f} % / {100 * vm['max']:.1f} %, P / R {loc['precision']:.2f} / {loc['recall']:.2f} "
        f"(exact {100 * vm_e['mean']:.2f} % / {100 * vm_e['max']:.1f} %, {loc_e['precision']:.2f} / {loc_e['recall']:.2f})",
        vm["mean"] <= vm_e["mean"] and vm["max"] <= vm_e["max"] and loc["precision"] >= loc_e["precision"]
        and loc["recall"] >= loc_e["recall"])

    # Each law onto its own target.
    for law in LAWS:
        scene = json.loads(json.dumps(s1))
        scene["material"].update(young_modulus=20000.0, law=law)
        truth = os.path.join(out, f"truth_own_{law}")
        rt.simulate(bcid, scene, truth)
        _, m, _ = registered(truth, os.path.join(truth, "surface.stl"), scene, f"own_{law}", config)
        mean = m["von_mises_rel_error"]["mean"]
        add("mean von Mises error <= 1 %", f"{LAWS[law]} onto its own target (20 kPa)", f"{100 * mean:.2g} %",
            mean <= 0.01)

    # The organ table: at least half the exact rows' median and mean error, P and R >= 0.9.
    for case in organ_table.CASES:
        c = organ_table.run_case(bcid, args.data, os.path.join(out, "organ"), case, args.config)
        e = organ_table.run_case(bcid, args.data, os.path.join(out, "organ_exact"), case, None)
        if c["metrics"] is None:
            add("half the exact rows' median and mean, P and R >= 0.9", c["name"],
                f"does not converge (exit {c['rc']}: {c['summary'].get('message', '')})", False)
            continue
        vm, loc = c["metrics"]["von_mises_rel_error"], c["metrics"]["forces"]["localisation"]
        figure = (f"{100 * vm['median']:.1f} % / {100 * vm['mean']:.1f} %, "
                  f"{loc['precision']:.2f} / {loc['recall']:.2f}")
        ok = loc["precision"] >= 0.9 and loc["recall"] >= 0.9
        if e["metrics"] is None:
            figure += " (the exact rows do not converge)"
        else:
            vm_e = e["metrics"]["von_mises_rel_error"]
            figure += f" (exact {100 * vm_e['median']:.1f} % / {100 * vm_e['mean']:.1f} %)"
            ok = ok and vm["median"] <= 0.5 * vm_e["median"] and vm["mean"] <= 0.5 * vm_e["mean"]
        add("half the exact rows' median and mean, P and R >= 0.9", c["name"], figure, ok)

    table = "\n".join([f"Configuration: `{os.path.relpath(args.config, ROOT)}` "
                       f"(`{open(args.config).read().strip()}`); {sum(verdicts)} of {len(verdicts)} floors met.",
                       "", "| floor | case | figure | verdict |", "|---|---|---|---|", *rows])
    print(table)
    write_block("one configuration", "Issue 14's floors with one configuration (bench/one_configuration.py)", table)


if __name__ == "__main__":
    main()
