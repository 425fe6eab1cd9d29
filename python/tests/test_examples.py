"""The Python examples run as a user runs them, and say what they claim."""
import json
import os
import subprocess
import sys


def run_example(source, name, out):
    r = subprocess.run([sys.executable, os.path.join(source, "examples", "python", name), str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_scenario_one_notebook(source, tmp_path):
    stdout = run_example(source, "scenario_one.py", tmp_path)
    s = json.load(open(tmp_path / "example.json"))
    assert s["regions"] == 2
    assert s["precision"] == 1.0 and s["recall"] == 1.0
    assert abs(s["resultant_y_N"] - s["weight_N"]) < 1e-9 * s["weight_N"]
    assert s["von_mises_mean"] < 0.0101
    assert "localisation: precision 1.00, recall 1.00" in stdout
    for folder in ("truth", "registered", "evaluation"):
        assert (tmp_path / folder / "summary.json").exists()


def test_sweep_over_a_decade_of_young_modulus(source, tmp_path):
    run_example(source, "sweep_young_modulus.py", tmp_path)
    s = json.load(open(tmp_path / "sweep.json"))
    E = [r["E"] for r in s["results"]]
    assert abs(E[0] - 2000) < 1e-9 and abs(E[-1] - 20000) < 1e-6 and len(E) == 6
    for r in s["results"]:  # the weight is carried at every E
        assert abs(r["resultant_N"][1] - s["weight_N"]) < 1e-6 * s["weight_N"]
    pulls = [abs(r["near_end_N"][2]) for r in s["results"]]
    assert pulls == sorted(pulls)  # the stiffer, the harder the ends pull
    assert 0.5 < s["pull_exponent"] < 1.0
    assert os.path.getsize(tmp_path / "sweep.png") > 10000
