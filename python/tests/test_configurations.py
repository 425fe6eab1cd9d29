"""Several configurations from Python (bcid.register with "configurations"): the same folders,
summaries and numbers as `bcid register` with the same config, and the CLI's errors."""
import json
import os
import subprocess

import pytest

import bcid
from conftest import MATERIAL

DOWN, SIDE = [0.0, -9.81, 0.0], [-9.81, 0.0, 0.0]  # gravity turned by 90 degrees about the beam's axis


@pytest.fixture(scope="module")
def two_configurations(tmp_path_factory, beam_scene):
    """The beam held at both ends under two gravities, as bcid simulate writes them, and the
    config that registers the first configuration's mesh onto both surfaces."""
    base = tmp_path_factory.mktemp("configurations")
    for name, g in (("down", DOWN), ("side", SIDE)):
        bcid.simulate(dict(beam_scene, gravity=g), out=base / name)
    config = {"source": str(base / "down" / "deformed.vtu"), "material": MATERIAL,
              "configurations": [{"name": "down", "target": str(base / "down" / "surface.stl"), "gravity": DOWN},
                                 {"name": "side", "target": str(base / "side" / "surface.stl"), "gravity": SIDE}]}
    return base, config


def test_register_runs_every_configuration_as_the_cli_does(source, two_configurations, tmp_path):
    base, config = two_configurations
    result = bcid.register(config, out=tmp_path / "py")
    assert isinstance(result, bcid.Configurations) and result.converged
    assert result.summary["loads"] == "change" and result.rest is None
    assert sorted(result.folders) == ["down", "side"]
    for name, folder in result.folders.items():
        for file in ("registered.vtu", "control_points.vtu", "boundary_conditions.json", "summary.json"):
            assert os.path.isfile(os.path.join(folder, file)), (name, file)
        assert result.summaries[name]["converged"]
        assert result.boundary_conditions[name]["regions"]
    by_name = {c["name"]: c for c in result.summary["configurations"]}
    # The source is the first configuration: onto itself nothing changes; onto the second the
    # identified change of loads carries m (g_side - g_down).
    assert by_name["down"]["total_weight_N"] == pytest.approx(0.0, abs=1e-12)
    assert by_name["side"]["balance_rel_error"] < 1e-6
    assert by_name["side"]["load_gravity_m_s2"] == pytest.approx([-9.81, 9.81, 0.0])

    path = tmp_path / "config.json"
    path.write_text(json.dumps(config))
    subprocess.run([os.environ.get("BCID_CLI", os.path.join(source, "build", "bcid")), "register", str(path),
                    "--out", str(tmp_path / "cli"), "-q"], check=True)
    with open(tmp_path / "cli" / "summary.json") as f:
        cli = {c["name"]: c for c in json.load(f)["configurations"]}
    for name in ("down", "side"):
        assert by_name[name]["iterations"] == cli[name]["iterations"]
        assert by_name[name]["identified_resultant_N"] == pytest.approx(cli[name]["identified_resultant_N"],
                                                                         rel=1e-12, abs=1e-15)
    assert bcid.register_configurations(path, out=tmp_path / "from-file").converged


def test_configuration_errors_are_the_clis(two_configurations, tmp_path):
    base, config = two_configurations
    with pytest.raises(bcid.Error, match="output folder"):
        bcid.register(config)
    with pytest.raises(bcid.Error, match="per configuration"):
        bcid.register(config, target=str(base / "side" / "surface.stl"), out=tmp_path / "x")
    missing = json.loads(json.dumps(config))
    del missing["configurations"][1]["gravity"]
    with pytest.raises(bcid.Error, match=r"configurations\[1\]: 'gravity' is missing"):
        bcid.register(missing, out=tmp_path / "missing")
    assert not (tmp_path / "missing" / "summary.json").exists()
    one = dict(config, loads="absolute", configurations=config["configurations"][:1])
    with pytest.raises(bcid.Error, match="absolute loads need at least two configurations"):
        bcid.register(one, out=tmp_path / "one")
