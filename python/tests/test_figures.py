"""bcid.figures: the static figures drawn from an evaluation (matplotlib), checked against the
numbers of metrics.json and as images."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import bcid
from bcid import figures

MATERIAL = {"young_modulus": 5000.0, "poisson_ratio": 0.45, "density": 1000.0}


@pytest.fixture(scope="module")
def evaluation(tmp_path_factory, source, truth_folder):
    """Scenario 1 registered and evaluated by the CLI, as a user's folders hold it."""
    root = tmp_path_factory.mktemp("figures")
    cli = os.environ.get("BCID_CLI", os.path.join(source, "build", "bcid"))
    subprocess.run([cli, "register", "--source", os.path.join(source, "examples", "beam.vtu"),
                    "--target", truth_folder / "surface.stl", "--young-modulus", "5000",
                    "--poisson-ratio", "0.45", "--density", "1000", "--gravity", "0", "-9.81", "0",
                    "--out", root / "reg", "-q"], check=True)
    # Relative paths, as a user in the folder types them.
    subprocess.run([cli, "evaluate", "--truth", truth_folder / "deformed.vtu", "--registered",
                    os.path.join("reg", "registered.vtu"), "--out", "eval", "-q"], check=True, cwd=root)
    return root


def image(path):
    import matplotlib.image
    return matplotlib.image.imread(path)


def drawn_fraction(pixels):
    """Share of pixels that are not the white background."""
    return float(np.mean(np.any(pixels[..., :3] < 0.9, axis=-1)))


def test_the_figures_draw_the_numbers_of_metrics_json(evaluation, truth_folder):
    metrics = json.load(open(evaluation / "eval" / "metrics.json"))
    drawn = figures.evaluation_figures(truth_folder / "deformed.vtu",
                                       evaluation / "reg" / "registered.vtu", evaluation / "out")
    e = drawn["errors_percent"] / 100
    v = metrics["von_mises_rel_error"]
    assert e.size == v["n"]
    assert np.median(e) == pytest.approx(v["median"], rel=1e-9)
    assert e.max() == pytest.approx(v["max"], rel=1e-9)
    loc = metrics["forces"]["localisation"]
    assert drawn["truth_significant"].size == loc["truth_nodes"]
    assert drawn["identified_significant"].size == loc["identified_nodes"]
    for name, (width, height) in {"boxplot.png": (720, 600), "forces.png": (960, 780),
                                  "von_mises.png": (1320, 660)}.items():
        pixels = image(evaluation / "out" / name)
        assert pixels.shape[:2] == (height, width), name
        assert 0.02 < drawn_fraction(pixels) < 0.8, name
    # The stress figure is coloured: the colour map's hues, not only grey axes.
    pixels = image(evaluation / "out" / "von_mises.png")[..., :3]
    assert np.mean(pixels.max(axis=-1) - pixels.min(axis=-1) > 0.3) > 0.02


def test_the_command_line_finds_the_meshes_through_metrics_json(evaluation, tmp_path):
    # Run from elsewhere: metrics.json's paths are relative to the folder evaluate ran in.
    r = subprocess.run([sys.executable, "-m", "bcid.figures", os.fspath(evaluation / "eval")],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert sorted(f for f in os.listdir(evaluation / "eval") if not f.startswith(".")) == ["boxplot.png", "forces.png", "metrics.json",
                                                       "summary.json", "von_mises.png"]


def test_bad_inputs_are_clear_errors(evaluation, truth_folder, tmp_path):
    r = subprocess.run([sys.executable, "-m", "bcid.figures", os.fspath(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "metrics.json: cannot read" in r.stderr
    with pytest.raises(ValueError, match="surface.stl: the truth holds no tetrahedra"):
        figures.evaluation_figures(truth_folder / "surface.stl", evaluation / "reg" / "registered.vtu", tmp_path)
    with pytest.raises(ValueError, match="threshold"):
        figures.evaluation_figures(truth_folder / "deformed.vtu", evaluation / "reg" / "registered.vtu",
                                   tmp_path, threshold=1.5)
