"""Steps shared by the study scripts of bench/: running a bcid command and scoring a
registration against its truth with `bcid evaluate`."""
import json
import os
import subprocess
import sys
import time


def run(cmd):
    """Runs cmd (a list); exits naming it and its stderr if it fails; returns its wall time (s)."""
    start = time.perf_counter()
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(map(str, cmd))}\n{r.stderr}")
    return time.perf_counter() - start


def score(bcid, truth_dir, registered_dir, evaluation_dir):
    """`bcid evaluate` of registered_dir/registered.vtu against truth_dir/deformed.vtu into
    evaluation_dir; returns (the registration's summary.json, the evaluation's metrics.json)."""
    run([bcid, "evaluate", "--truth", os.path.join(truth_dir, "deformed.vtu"),
         "--registered", os.path.join(registered_dir, "registered.vtu"), "--out", evaluation_dir, "-q"])
    with open(os.path.join(registered_dir, "summary.json")) as s, open(os.path.join(evaluation_dir, "metrics.json")) as m:
        return json.load(s), json.load(m)
