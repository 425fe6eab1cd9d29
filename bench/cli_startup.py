#!/usr/bin/env python3
"""End-to-end times of short CLI runs (start-up, reading, writing) for one or more bcid binaries,
run in turn so that two builds are compared under the same load: best of N wall times.

    /usr/bin/python3 bench/cli_startup.py build/bcid [OTHER/bcid ...] [--repeats 15]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def best_ms(cmd, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr}")
        best = min(best, time.perf_counter() - start)
    return best * 1e3


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("bcid", nargs="+", help="bcid launchers (build/bcid)")
    parser.add_argument("--repeats", type=int, default=15, help="runs per command and binary (best kept)")
    parser.add_argument("--rounds", type=int, default=2, help="rounds over all binaries")
    args = parser.parse_args()
    scene = os.path.join(ROOT, "examples", "beam-fixed-both-ends.json")
    beam = os.path.join(ROOT, "examples", "beam.vtu")
    with tempfile.TemporaryDirectory() as tmp:
        sim = os.path.join(tmp, "sim")
        subprocess.run([args.bcid[0], "simulate", scene, "--out", sim, "-q"], check=True)

        def register(bcid, target):
            return [bcid, "register", "--out", os.path.join(tmp, "reg"), "--source", beam, "--target", target,
                    "--young-modulus", "5000", "--poisson-ratio", "0.45", "--density", "1000",
                    "--gravity", "0", "-9.81", "0", "-q", "--threads", "1"]

        cases = [("bcid --version", lambda b: [b, "--version"], args.repeats),
                 ("bcid info examples/beam.vtu", lambda b: [b, "info", beam], args.repeats),
                 ("bcid simulate scenario 1 (writes STL)",
                  lambda b: [b, "simulate", scene, "--out", os.path.join(tmp, "s"), "-q", "--threads", "1"], 7),
                 ("bcid register scenario 1 onto surface.stl", lambda b: register(b, os.path.join(sim, "surface.stl")), 5),
                 ("bcid register scenario 1 onto surface.vtu", lambda b: register(b, os.path.join(sim, "surface.vtu")), 5)]
        results = {b: {name: [] for name, _, _ in cases} for b in args.bcid}
        for _ in range(args.rounds):
            for b in args.bcid:
                for name, cmd, repeats in cases:
                    results[b][name].append(best_ms(cmd(b), repeats))
    print("| case | " + " | ".join(args.bcid) + " |")
    print("|---|" + "---|" * len(args.bcid))
    for name, _, _ in cases:
        print(f"| {name} | " + " | ".join(" / ".join(f"{t:.1f}" for t in results[b][name]) + " ms" for b in args.bcid) + " |")


if __name__ == "__main__":
    main()
