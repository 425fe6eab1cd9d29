#!/usr/bin/python3
"""Sensitivity of the registration to noise on the target: the paper's scenario 1, its target
surface with Gaussian noise of standard deviation sigma on every vertex (numpy, seed 0),
registered with exact rows and with compliant ones, scored by `bcid evaluate`. Prints the table
and writes it into bench/RESULTS.md. Usage: bench/noise_study.py [--bcid build/bcid] [--out DIR]"""
import argparse
import os

import meshio
import numpy as np

from results_block import write_block
from study import run, score

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MATERIAL = ["--young-modulus", "5000", "--poisson-ratio", "0.45", "--density", "1000",
            "--gravity", "0", "-9.81", "0"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "noise_study"))
    args = parser.parse_args()
    truth = os.path.join(args.out, "truth")
    run([args.bcid, "simulate", os.path.join(ROOT, "examples", "beam-fixed-both-ends.json"), "--out", truth, "-q"])
    surface = meshio.read(os.path.join(truth, "surface.stl"))
    lines = ["| noise sigma | compliance (m/N) | von Mises error mean / max | localisation P / R | "
             "mean control distance |", "|---|---|---|---|---|"]
    for sigma in (0.0, 1e-5, 5e-5):
        noisy = meshio.Mesh(surface.points + np.random.default_rng(0).normal(0.0, sigma, surface.points.shape),
                            surface.cells)
        target = os.path.join(args.out, f"target_{sigma:g}.stl")
        meshio.write(target, noisy)
        for compliance in (0.0, 1e-2, 1.0):
            reg = os.path.join(args.out, f"reg_{sigma:g}_{compliance:g}")
            ev = reg + "_eval"
            run([args.bcid, "register", "--source", os.path.join(ROOT, "examples", "beam.vtu"), "--target", target,
                 *MATERIAL, "--compliance", str(compliance), "--out", reg, "-q"])
            s, m = score(args.bcid, truth, reg, ev)
            vm, loc = m["von_mises_rel_error"], m["forces"]["localisation"]
            lines.append(f"| {1e6 * sigma:.0f} um | {compliance:g} | {100 * vm['mean']:.1f} % / {100 * vm['max']:.0f} % | "
                         f"{loc['precision']:.2f} / {loc['recall']:.2f} | {s['mean_control_point_distance_m']:.1e} m |")
    table = "\n".join(lines)
    print(table)
    write_block("noise study", "Target noise (bench/noise_study.py)", table)


if __name__ == "__main__":
    main()
