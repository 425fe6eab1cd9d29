#!/usr/bin/python3
"""Reproduces the paper's table (Peterlik et al. 2014, section 4.1) with bcid: builds the two beam
scenarios, runs the direct simulations, the registrations (constraint method and penalty
baseline) and the evaluations, prints the table and writes it into bench/RESULTS.md between the
markers below. Usage: bench/paper_table.py [--bcid build/bcid] [--out out/paper_table]."""
import argparse
import os

from results_block import write_block
from study import run, score

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER = {1: (0.1, 14.6, "139 above 2.7 %"), 2: (8.5, 117.3, "62 above 23.8 %")}
SCENES = {1: "beam-fixed-both-ends.json", 2: "beam-on-plane-with-cube.json"}
MATERIAL = ["--young-modulus", "5000", "--poisson-ratio", "0.45", "--density", "1000",
            "--gravity", "0", "-9.81", "0"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "paper_table"))
    args = parser.parse_args()
    rows = []
    for scenario in (1, 2):
        base = os.path.join(args.out, f"scenario{scenario}")
        truth = os.path.join(base, "truth")
        t_direct = run([args.bcid, "simulate", os.path.join(ROOT, "examples", SCENES[scenario]), "--out", truth, "-q"])
        for method in ("constraint", "penalty"):
            reg = os.path.join(base, method)
            t_reg = run([args.bcid, "register", "--source", os.path.join(ROOT, "examples", "beam.vtu"),
                         "--target", os.path.join(truth, "surface.stl"), *MATERIAL, "--method", method,
                         "--out", reg, "-q"])
            ev = os.path.join(base, method + "_eval")
            s, m = score(args.bcid, truth, reg, ev)
            vm, f = m["von_mises_rel_error"], m["forces"]
            rows.append({
                "scenario": scenario, "method": method,
                "mean": 100 * vm["mean"], "max": 100 * vm["max"], "outliers": vm["outliers"],
                "threshold": 100 * vm["outlier_threshold"], "n": vm["n"],
                "resultant_error": f["resultant_rel_error"],
                "precision": f["localisation"]["precision"], "recall": f["localisation"]["recall"],
                "angle": f["direction"]["mean_angle_deg"],
                "distance": s["mean_control_point_distance_m"],
                "t_direct": t_direct, "t_reg": t_reg,
            })
    lines = [
        "| scenario | method | mean von Mises error (paper) | max (paper) | outliers (paper) | "
        "resultant error | localisation P / R | mean force angle | mean control distance | "
        "direct / registration wall time |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = PAPER[r["scenario"]]
        lines.append(
            f"| {r['scenario']} | {r['method']} | {r['mean']:.2f} % ({p[0]} %) | {r['max']:.1f} % ({p[1]} %) | "
            f"{r['outliers']} of {r['n']} above {r['threshold']:.1f} % ({p[2]}) | {r['resultant_error']:.1e} | "
            f"{r['precision']:.2f} / {r['recall']:.2f} | {r['angle']:.1f} deg | {r['distance']:.1e} m | "
            f"{r['t_direct']:.2f} s / {r['t_reg']:.2f} s |")
    table = "\n".join(lines)
    print(table)
    write_block("paper table", "The paper's table (bench/paper_table.py)", table)

if __name__ == "__main__":
    main()
