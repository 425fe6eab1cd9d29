#!/usr/bin/python3
"""The regularised identification against the exact rows (README, The regularised
identification): the paper's scenario 1 with Gaussian noise on its target surface (numpy, seed
0, as bench/noise_study.py), scenario 2 clean, and scenario 1 at E = 20 kPa made by one material
law and registered with another. Scored by `bcid evaluate`; prints both tables and writes them
into bench/RESULTS.md. About a minute.
Usage: bench/regularised_table.py [--bcid build/bcid] [--out DIR]"""
import argparse
import json
import os

import meshio
import numpy as np

from results_block import write_block
from study import run

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = os.path.join(ROOT, "examples")
MESH = os.path.join(EXAMPLES, "beam.vtu")
# 2 mm of the beam's diagonal (62 mm): the model-error table's share of force near the ends.
NEAR_2MM = "0.0323"
# The noise level at the start of the forces' plateau (README, Choosing the tolerance).
PLATEAU = ["--identification", "regularised", "--noise-selection", "plateau"]
# --prior-exponent: the regularised runs' p (default: bcid's, 1)
PRIOR_EXPONENT = None


def material_flags(scene):
    m = scene["material"]
    flags = ["--young-modulus", str(m["young_modulus"]), "--poisson-ratio", str(m["poisson_ratio"]),
             "--density", str(m["density"]), "--gravity", *map(str, scene["gravity"])]
    if "law" in m:
        flags += ["--law", m["law"]]
    return flags


def simulate(bcid, scene, out):
    """The truth of `scene` (a dict whose mesh is examples/beam.vtu) in out/."""
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "scene.json")
    with open(path, "w") as f:
        json.dump(dict(scene, mesh=MESH), f)
    run([bcid, "simulate", path, "--out", out, "-q"])


def register(bcid, target, scene, out, extra, config=None):
    """Registers the beam onto `target` with `scene`'s material, the registration JSON `config`
    (if any) and the flags `extra`; returns the registration's summary with its wall time."""
    if PRIOR_EXPONENT is not None and "regularised" in extra:
        extra = [*extra, "--prior-exponent", str(PRIOR_EXPONENT)]
    wall = run([bcid, "register", *([config] if config else []), "--source", MESH, "--target", target,
                *material_flags(scene), *extra, "--out", out, "-q"])
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    summary["wall_s"] = wall
    return summary


def evaluate(bcid, truth, reg, near_fraction):
    ev = reg + "_eval"
    cmd = [bcid, "evaluate", "--truth", os.path.join(truth, "deformed.vtu"),
           "--registered", os.path.join(reg, "registered.vtu"), "--out", ev, "-q"]
    if near_fraction:
        cmd += ["--near-fraction", near_fraction]
    run(cmd)
    with open(os.path.join(ev, "metrics.json")) as f:
        return json.load(f)


def noise_of(summary):
    reg = summary.get("regularised") or {}
    return reg.get("noise_level_m")


def main():
    global PRIOR_EXPONENT
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "regularised_table"))
    parser.add_argument("--prior-exponent", type=float, help="p of the regularised runs' force prior (blocks of "
                        "their own in bench/RESULTS.md)")
    args = parser.parse_args()
    PRIOR_EXPONENT = args.prior_exponent
    with open(os.path.join(EXAMPLES, "beam-fixed-both-ends.json")) as f:
        s1 = json.load(f)
    with open(os.path.join(EXAMPLES, "beam-on-plane-with-cube.json")) as f:
        s2 = json.load(f)

    lines = ["| case | identification | localisation P / R | force within 5 % of size of the truth's "
             "constraint nodes | von Mises error mean / max | time |", "|---|---|---|---|---|---|"]

    def row(case, label, truth, target, scene, extra, name):
        reg = os.path.join(args.out, name)
        s = register(args.bcid, target, scene, reg, extra)
        m = evaluate(args.bcid, truth, reg, None)
        vm, loc = m["von_mises_rel_error"], m["forces"]["localisation"]
        sigma = noise_of(s)
        if sigma is not None and "plateau" in extra:
            label += f" (sigma {1e6 * sigma:.2g} um)"
        elif sigma is not None and "--noise-level" not in extra:
            label += f" (sigma estimated {1e6 * sigma:.2g} um)"
        lines.append(f"| {case} | {label} | {loc['precision']:.2f} / {loc['recall']:.2f} | "
                     f"{100 * m['forces']['near_truth']['force_fraction']:.1f} % | {100 * vm['mean']:.2f} % / "
                     f"{100 * vm['max']:.1f} % | {s['wall_s']:.1f} s |")
        print(lines[-1], flush=True)

    truth1 = os.path.join(args.out, "truth_s1")
    simulate(args.bcid, s1, truth1)
    surface = meshio.read(os.path.join(truth1, "surface.stl"))
    for sigma in (0.0, 1e-5, 5e-5):
        noisy = meshio.Mesh(surface.points + np.random.default_rng(0).normal(0.0, sigma, surface.points.shape),
                            surface.cells)
        target = os.path.join(args.out, f"target_{sigma:g}.stl")
        meshio.write(target, noisy)
        case = "scenario 1, clean" if sigma == 0.0 else f"scenario 1, {1e6 * sigma:.0f} um"
        row(case, "exact", truth1, target, s1, [], f"s1_{sigma:g}_exact")
        if sigma > 0.0:
            row(case, "regularised, sigma given", truth1, target, s1,
                ["--identification", "regularised", "--noise-level", str(sigma)], f"s1_{sigma:g}_given")
        row(case, "regularised", truth1, target, s1, ["--identification", "regularised"], f"s1_{sigma:g}_estimated")
        row(case, "regularised, plateau", truth1, target, s1, PLATEAU, f"s1_{sigma:g}_plateau")
    truth2 = os.path.join(args.out, "truth_s2")
    simulate(args.bcid, s2, truth2)
    target2 = os.path.join(truth2, "surface.stl")
    row("scenario 2, clean", "exact", truth2, target2, s2, [], "s2_exact")
    row("scenario 2, clean", "regularised", truth2, target2, s2, ["--identification", "regularised"], "s2_estimated")
    row("scenario 2, clean", "regularised, plateau", truth2, target2, s2, PLATEAU, "s2_plateau")
    # hold_unmoved: the nodes the target shows unmoved held (1 um: the float32 STL's rounding is
    # 4 nm); on a noisy target a tolerance above the noise also takes the nodes next to the fixed
    # faces, which move by less than it.
    hold = ["--hold-unmoved", "1e-6"]
    target1 = os.path.join(args.out, "target_0.stl")
    row("scenario 1, clean", "exact, hold_unmoved 1 um", truth1, target1, s1, hold, "s1_0_exact_hold")
    row("scenario 1, clean", "regularised, hold_unmoved 1 um", truth1, target1, s1,
        ["--identification", "regularised", *hold], "s1_0_estimated_hold")
    row("scenario 1, 10 um", "regularised, sigma given, hold_unmoved 20 um", truth1,
        os.path.join(args.out, "target_1e-05.stl"), s1,
        ["--identification", "regularised", "--noise-level", "1e-05", "--hold-unmoved", "2e-05"], "s1_1e-05_given_hold")
    row("scenario 2, clean", "exact, hold_unmoved 1 um", truth2, target2, s2, hold, "s2_exact_hold")
    row("scenario 2, clean", "regularised, hold_unmoved 1 um", truth2, target2, s2,
        ["--identification", "regularised", *hold], "s2_estimated_hold")
    noise_table = "\n".join(lines)

    # Model error: scenario 1 at 20 kPa made by one law, registered with the other.
    lines2 = ["| target law -> model law | exact | regularised, sigma estimated | regularised, sigma 2 um given | "
              "exact, hold_unmoved 1 um | regularised, plateau | time (exact / estimated / given / held / plateau) |",
              "|---|---|---|---|---|---|---|"]
    for made, model in (("stvk", "corotational"), ("corotational", "stvk")):
        scene = json.loads(json.dumps(s1))
        scene["material"]["young_modulus"] = 20000.0
        scene["material"]["law"] = made
        truth = os.path.join(args.out, f"truth_{made}")
        simulate(args.bcid, scene, truth)
        reg_scene = json.loads(json.dumps(scene))
        reg_scene["material"]["law"] = model
        cells, times = [], []
        for label, extra in (("exact", []), ("estimated", ["--identification", "regularised"]),
                             ("given", ["--identification", "regularised", "--noise-level", "2e-6"]),
                             ("held", hold), ("plateau", PLATEAU)):
            reg = os.path.join(args.out, f"law_{made}_{model}_{label}")
            s = register(args.bcid, os.path.join(truth, "surface.stl"), reg_scene, reg, extra)
            m = evaluate(args.bcid, truth, reg, NEAR_2MM)
            cell = f"{100 * m['forces']['near_truth']['force_fraction']:.1f} %"
            sigma = noise_of(s)
            if label in ("estimated", "plateau") and sigma is not None:
                cell += f" (sigma {1e6 * sigma:.2g} um)"
            cells.append(cell)
            times.append(f"{s['wall_s']:.1f}")
        names = {"stvk": "St. Venant-Kirchhoff", "corotational": "co-rotational"}
        lines2.append(f"| {names[made]} -> {names[model]} | " + " | ".join(cells) + f" | {' / '.join(times)} s |")
        print(lines2[-1], flush=True)
    law_table = "\n".join(lines2)
    print(noise_table)
    print()
    print(law_table)
    suffix = f", p {PRIOR_EXPONENT:g}" if PRIOR_EXPONENT is not None else ""
    title = f" with p = {PRIOR_EXPONENT:g}" if PRIOR_EXPONENT is not None else ""
    write_block("regularised, noise" + suffix, f"The regularised identification{title} (bench/regularised_table.py)",
                noise_table)
    write_block("regularised, model error" + suffix,
                f"The regularised identification under model error{title} (bench/regularised_table.py)", law_table)


if __name__ == "__main__":
    main()
