"""The issue-15 performance table: each case of the floors in its own process (so that no case
inherits another's heap), in-process through Google Benchmark and end to end through the CLI,
on one and on two threads. Writes the table into bench/RESULTS.md between its markers.
Usage:
    bench/performance.py [--build build] [--skip-100k]

In-process: build/bench/bcid_benchmarks with BCID_THREADS=1 or 2 (the TBB loops and the
factorisation's BLAS-3 calls, linalg/parallel_blas.hpp; OpenBLAS's own threads and CHOLMOD's OpenMP
loop are capped at one thread, as the `bcid` launcher does) and
the launcher's malloc tunables (again with glibc's defaults on one thread), the wall time of one
registration or solve (the benchmark's target is made before the clock starts).
End to end: `bcid simulate` and `bcid register` on files, reading and writing included, timed
from outside (best of three)."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from results_block import write_block

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (label, benchmark regex, floor in seconds or None)
CASES = [
    ("direct scenario 1 (paper beam, 4350 tets)", "BM_ScenarioOneFullSolve/beam100k:0$", 0.030),
    ("registration scenario 1", "BM_RegistrationScenarioOne/", 0.100),
    ("registration scenario 2", "BM_RegistrationScenarioTwo/", 0.100),
    ("registration liver2, E 1 kPa (organ table)", "BM_RegistrationLiver2/", 0.500),
    ("registration 35k beam (11 x 11 x 60 nodes)", "BM_RegistrationBeam35k/", 2.0),
    ("direct 100k beam (16 x 16 x 76 nodes)", "BM_ScenarioOneFullSolve/beam100k:1/", None),
    ("registration 100k beam", "BM_RegistrationBeam100k/", 20.0),
]


# The malloc tunables the `bcid` launcher sets (app/launcher.cpp).
TUNABLES = "glibc.malloc.hugetlb=1:glibc.malloc.trim_threshold=1073741824:glibc.malloc.mmap_threshold=33554432"


def in_process(binary, regex, threads, tunables=True):
    env = dict(os.environ, BCID_THREADS=str(threads), OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
    if tunables:
        env["GLIBC_TUNABLES"] = TUNABLES
    else:
        env.pop("GLIBC_TUNABLES", None)
    r = subprocess.run([binary, f"--benchmark_filter={regex}", "--benchmark_format=json"],
                       capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"{regex}: the benchmark failed ({r.returncode}):\n{r.stderr}")
    try:
        report = json.loads(r.stdout)
    except json.JSONDecodeError:
        sys.exit(f"{regex}: no JSON from the benchmark:\n{r.stdout[:500]}\n{r.stderr[:500]}")
    runs = [b for b in report["benchmarks"] if b.get("run_type") == "iteration"]
    if not runs:
        sys.exit(f"{regex}: no benchmark matched")
    b = runs[0]
    if b.get("error_occurred"):
        return None, b.get("error_message", "error")
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
    return b["real_time"] * scale, b


def cli_best(cmd, threads, repeats=3):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        r = subprocess.run([*cmd, "--threads", str(threads), "-q"], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{' '.join(cmd)}: failed ({r.returncode}):\n{r.stderr}")
        best = min(best, time.perf_counter() - start)
    return best


def fmt_time(t):
    return "-" if t is None else (f"{t * 1e3:.1f} ms" if t < 1.0 else f"{t:.2f} s")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--skip-100k", action="store_true", help="leave out the two 100k cases (minutes)")
    args = parser.parse_args()
    binary = os.path.join(args.build, "bench", "bcid_benchmarks")
    bcid = os.path.join(args.build, "bcid")
    lines = ["| case | one thread | two threads | one thread, glibc's malloc defaults | Newton iterations | peak memory | floor |",
             "|---|---|---|---|---|---|---|"]
    for label, regex, floor in CASES:
        if args.skip_100k and "100k" in label:
            continue
        t1, b1 = in_process(binary, regex, 1)
        t2, b2 = in_process(binary, regex, 2)
        t0, _ = in_process(binary, regex, 1, tunables=False)
        if t1 is None or t2 is None:
            lines.append(f"| {label} | {b1 if t1 is None else fmt_time(t1)} | {b2 if t2 is None else fmt_time(t2)} | | | | |")
            continue
        its = int(b1.get("newton_iterations", 0))
        mem = b1.get("peak_rss_MiB", 0.0)
        met = "" if floor is None else (f"{fmt_time(floor)}: **met**" if max(t1, t2) <= floor else f"{fmt_time(floor)}: not met")
        lines.append(f"| {label} | {fmt_time(t1)} | {fmt_time(t2)} | {fmt_time(t0)} | {its} | {mem:.0f} MiB | {met} |")
        print(lines[-1], flush=True)
    # End to end: the paper's scenario 1 through the CLI (files in and out).
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(ROOT, "examples", "beam-fixed-both-ends.json")
        sim = os.path.join(tmp, "sim")
        subprocess.run([bcid, "simulate", scene, "--out", sim, "-q"], check=True)
        reg_cmd = [bcid, "register", "--out", os.path.join(tmp, "reg"), "--source", os.path.join(ROOT, "examples", "beam.vtu"),
                   "--target", os.path.join(sim, "surface.stl"), "--young-modulus", "5000", "--poisson-ratio", "0.45",
                   "--density", "1000", "--gravity", "0", "-9.81", "0"]
        for label, cmd in [("CLI `bcid simulate` scenario 1, end to end", [bcid, "simulate", scene, "--out", os.path.join(tmp, "s")]),
                           ("CLI `bcid register` scenario 1, end to end", reg_cmd),
                           ("CLI `bcid --version` (start-up alone)", None)]:
            if cmd is None:
                best = float("inf")
                for _ in range(5):
                    start = time.perf_counter()
                    subprocess.run([bcid, "--version"], capture_output=True, check=True)
                    best = min(best, time.perf_counter() - start)
                lines.append(f"| {label} | {fmt_time(best)} | | | | | |")
            else:
                lines.append(f"| {label} | {fmt_time(cli_best(cmd, 1))} | {fmt_time(cli_best(cmd, 2))} | | | | |")
            print(lines[-1], flush=True)
    table = "\n".join(lines)
    print(table)
    write_block("performance table", "Performance (issue 15, bench/performance.py)", table)


if __name__ == "__main__":
    main()
