"""pytest options of the bcid package tests: --source is the repository (examples, data)."""
import os

import pytest


def pytest_addoption(parser):
    parser.addoption("--source", default=os.path.join(os.path.dirname(__file__), "..", ".."))


@pytest.fixture(scope="session")
def source(request):
    return os.path.abspath(request.config.getoption("--source"))


@pytest.fixture(scope="session")
def beam_scene(source):
    with open(os.path.join(source, "examples", "beam-fixed-both-ends.json")) as f:
        import json
        scene = json.load(f)
    scene["mesh"] = os.path.join(source, "examples", "beam.vtu")
    return scene


@pytest.fixture(scope="session")
def truth_folder(tmp_path_factory, beam_scene):
    """The truth written as bcid simulate writes it (surface.stl: the target as files hold it)."""
    import bcid
    out = tmp_path_factory.mktemp("truth")
    bcid.simulate(beam_scene, out=out)
    return out


@pytest.fixture(scope="session")
def truth(beam_scene):
    import bcid
    return bcid.simulate(beam_scene)


MATERIAL = {"young_modulus": 5000.0, "poisson_ratio": 0.45, "density": 1000.0}
