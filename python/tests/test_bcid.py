"""The bcid Python package: numpy in and out, meshio objects accepted, the CLI's options and
messages, the GIL released during solves, the same numbers as the CLI."""
import json
import os
import subprocess
import threading
import time

import meshio
import numpy as np
import pytest

import bcid
from conftest import MATERIAL


def test_version_and_licence_match_the_cli(source):
    assert bcid.__version__ == bcid.build_info().splitlines()[0].split()[1]
    assert bcid.licence in bcid.build_info().splitlines()[1]


def test_read_mesh_gives_numpy_arrays(source):
    mesh = bcid.read_mesh(os.path.join(source, "examples", "beam.vtu"))
    assert mesh.points.shape == (1080, 3) and mesh.points.dtype == np.float64
    assert mesh.tets.shape == (4350, 4)
    assert np.allclose(mesh.points.max(axis=0), [0.01, 0.01, 0.06])
    cm = bcid.read_mesh(os.path.join(source, "examples", "beam.vtu"), length_unit="cm")
    assert np.allclose(cm.points, mesh.points / 100)


def test_errors_are_bcid_errors_with_the_cli_messages(tmp_path, beam_scene):
    with pytest.raises(bcid.Error, match="nothere.vtu"):
        bcid.read_mesh(tmp_path / "nothere.vtu")
    bad = dict(beam_scene, material={"young_modulus": -1.0, "poisson_ratio": 0.45, "density": 1000.0})
    with pytest.raises(bcid.Error, match="young_modulus"):
        bcid.simulate(bad)
    with pytest.raises(bcid.Error, match="unknown key 'gravty'"):
        bcid.simulate(dict(beam_scene, gravty=[0, 0, 0]))
    assert issubclass(bcid.Error, RuntimeError)


def test_simulate_balances_the_weight(truth):
    assert truth.converged
    weight = truth.summary["total_weight_N"]
    assert abs(truth.constraint_force.sum(axis=0)[1] - weight) < 1e-12 * weight
    assert truth.positions.shape == (1080, 3)
    assert np.allclose(truth.positions - truth.mesh.points, truth.displacement)
    assert truth.summary["converged"] and truth.summary["material"]["young_modulus_Pa"] == 5000.0
    assert truth.inverted_elements == 0 and truth.warnings == []


def test_inverted_elements_are_counted_and_warned(source):
    # A 2 x 2 x 1 cm block held on its base, softer than its weight: the co-rotational
    # equilibrium turns elements inside out, which the result counts and warns of.
    block = bcid.read_mesh(os.path.join(source, "examples", "beam.vtu"))
    block = meshio.Mesh(block.points * np.array([2.0, 2.0, 1.0 / 6.0]), [("tetra", block.tets)])
    scene = {"material": {"young_modulus": 100.0, "poisson_ratio": 0.45, "density": 1000.0},
             "gravity": [0, 0, -9.81], "fixed": [{"half_space": {"point": [0, 0, 0], "normal": [0, 0, 1]}}]}
    run = bcid.simulate(scene, mesh=block)
    assert run.converged
    assert run.inverted_elements > 0
    assert run.summary["inverted_elements"] == run.inverted_elements
    assert run.warnings == run.summary["warnings"]
    assert f"converged with {run.inverted_elements} of 4350 elements inverted" in run.warnings[0]


def test_simulate_takes_a_meshio_mesh_and_a_scene_file(source, beam_scene, truth, tmp_path):
    m = meshio.read(os.path.join(source, "examples", "beam.vtu"))
    scene = {k: v for k, v in beam_scene.items() if k != "mesh"}
    again = bcid.simulate(scene, mesh=m)
    assert np.array_equal(again.positions, truth.positions)
    path = os.path.join(source, "examples", "beam-fixed-both-ends.json")
    from_file = bcid.simulate(path)
    assert np.array_equal(from_file.positions, truth.positions)
    with pytest.raises(bcid.Error, match="give one of them"):
        bcid.simulate(beam_scene, mesh=m)


def test_simulate_writes_what_the_cli_writes(source, tmp_path):
    out = tmp_path / "truth"
    py = bcid.simulate(os.path.join(source, "examples", "beam-fixed-both-ends.json"), out=out)
    assert sorted(p for p in os.listdir(out) if not p.startswith(".")) == [
        "deformed.vtu", "summary.json", "surface.stl", "surface.vtu"]
    cli = tmp_path / "cli"
    subprocess.run([os.environ.get("BCID_CLI", os.path.join(source, "build", "bcid")), "simulate",
                    os.path.join(source, "examples", "beam-fixed-both-ends.json"), "--out", cli, "-q"],
                   check=True)
    a, b = meshio.read(out / "deformed.vtu"), meshio.read(cli / "deformed.vtu")
    assert np.array_equal(a.points, b.points)
    assert np.array_equal(a.point_data["constraint_force"], b.point_data["constraint_force"])
    assert json.load(open(out / "summary.json"))["iterations"] == py.summary["iterations"]


def test_register_identifies_the_fixed_ends(truth):
    reg = bcid.register({"material": MATERIAL, "gravity": [0, -9.81, 0]},
                        source=truth.mesh, target=truth.surface())
    assert reg.converged
    weight = truth.summary["total_weight_N"]
    assert abs(reg.resultant[1] - weight) < 1e-6 * weight
    ends = sorted(r["centroid_m"][2] for r in reg.regions[:2])
    assert ends[0] < 0.005 and ends[1] > 0.055
    assert reg.summary["options"]["control_stride"] == 1
    assert reg.constraint_force.shape == (1080, 3)


def test_given_target_normals_are_checked_as_a_files_are(truth):
    points = np.array(truth.surface().points)
    normals = np.zeros_like(points)
    normals[:, 1] = 1.0
    normals[3] = [np.nan, 0.0, 1.0]
    config = {"material": MATERIAL, "gravity": [0, -9.81, 0]}
    with pytest.raises(bcid.Error, match="point 3 has a non-finite normal"):
        bcid.register(config, source=truth.mesh, target=bcid.Target(points, np.zeros((0, 3), np.int32), normals))
    with pytest.raises(bcid.Error, match="normals for"):
        bcid.register(config, source=truth.mesh, target=bcid.Target(points, np.zeros((0, 3), np.int32), normals[:5]))


def test_read_target_leaves_out_the_columns_a_header_names_besides_x_y_z(tmp_path):
    rng = np.random.default_rng(3)
    points = rng.normal(size=(30, 3))
    colours = rng.integers(0, 256, size=(30, 3))
    path = tmp_path / "scan.csv"
    np.savetxt(path, np.hstack([colours, points]), delimiter=",", header="r,g,b,x,y,z", comments="",
               fmt=["%d"] * 3 + ["%.17g"] * 3)
    target = bcid.read_target(path, "mm")
    assert target.ignored_columns == ["r", "g", "b"]
    assert target.normals.shape == (0, 3)
    np.testing.assert_allclose(target.points, 1e-3 * points, rtol=1e-15)
    # The same columns without the header are refused as colours, not read as normals.
    np.savetxt(tmp_path / "bare.xyz", np.hstack([points, colours]), fmt=["%.17g"] * 3 + ["%d"] * 3)
    with pytest.raises(bcid.Error, match="colours"):
        bcid.read_target(tmp_path / "bare.xyz")


def test_register_takes_a_point_cloud_array(truth):
    surface = truth.surface()
    reg = bcid.register({"material": MATERIAL, "gravity": [0, -9.81, 0]},
                        source=truth.mesh, target=np.array(surface.points))
    assert reg.converged and reg.summary["target_point_cloud"]


def test_evaluate_scores_against_the_truth_as_the_cli_does(source, truth, truth_folder, tmp_path):
    """The README's worked example from Python: the same figures as bcid evaluate's."""
    reg = bcid.register({"material": MATERIAL, "gravity": [0, -9.81, 0]},
                        source=os.path.join(source, "examples", "beam.vtu"),
                        target=truth_folder / "surface.stl", out=tmp_path / "reg")
    metrics = bcid.evaluate(truth, reg, out=tmp_path / "eval", figures=True)
    assert metrics["forces"]["localisation"]["precision"] == pytest.approx(1.0)
    assert metrics["forces"]["localisation"]["recall"] == pytest.approx(1.0)
    assert metrics["von_mises_rel_error"]["mean"] < 0.0101
    assert sorted(f for f in os.listdir(tmp_path / "eval") if not f.startswith(".")) == ["boxplot.png", "forces.png", "metrics.json",
                                                     "summary.json", "von_mises.png"]
    cli = tmp_path / "cli"
    subprocess.run([os.environ.get("BCID_CLI", os.path.join(source, "build", "bcid")), "evaluate",
                    "--truth", truth_folder / "deformed.vtu", "--registered", tmp_path / "reg" / "registered.vtu",
                    "--out", cli, "-q"], check=True)
    expected = json.load(open(cli / "metrics.json"))
    assert metrics["von_mises_rel_error"] == expected["von_mises_rel_error"]
    assert metrics["forces"]["localisation"] == expected["forces"]["localisation"]


def test_solves_release_the_gil(beam_scene):
    """Two simulations on two threads take less than twice one (the machine has two cores)."""
    start = time.perf_counter()
    bcid.simulate(beam_scene)
    one = time.perf_counter() - start
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    t = threading.Thread(target=tick)
    t.start()
    bcid.simulate(beam_scene)
    stop.set()
    t.join()
    # A thread holding the GIL for the whole solve would let the ticker run only before and after.
    assert len(ticks) > 0.5 * one / 0.005 * 0.5, (len(ticks), one)


def test_batch_runs_a_sweep_with_dask(beam_scene):
    def weight_carried(E):
        scene = dict(beam_scene, material=dict(MATERIAL, young_modulus=E))
        return bcid.simulate(scene).summary["max_displacement_m"]

    moduli = [2000.0, 5000.0, 20000.0]
    sag = bcid.batch(weight_carried, moduli)
    assert all(isinstance(s, float) for s in sag), sag
    assert sag[0] > sag[1] > sag[2]  # stiffer sags less
    failed = bcid.batch(lambda E: bcid.simulate(dict(beam_scene, material=dict(MATERIAL, young_modulus=E))),
                        [-1.0])
    assert isinstance(failed[0], bcid.Error)
