"""bcid: model-based identification of anatomical boundary conditions.

The C++ library and the command line's options, from Python: meshes and results as numpy
arrays (meshio meshes accepted wherever a mesh is expected), configurations as the dicts of the
CLI's JSON files (README, app/config/OPTIONS.md), errors as bcid.Error with the CLI's messages.
The solves release the GIL, so threads (and Dask, bcid.batch) run them in parallel.

    import bcid
    truth = bcid.simulate({"mesh": "examples/beam.vtu", "material": {...}, "gravity": [0, -9.81, 0],
                           "fixed": [...]})
    reg = bcid.register({"material": {...}, "gravity": [0, -9.81, 0]},
                        source="examples/beam.vtu", target=truth.surface())
    reg.regions            # the identified boundary conditions
    bcid.evaluate(truth, reg, out="eval")["forces"]["localisation"]
"""
import json as _json
import os as _os
import sys as _sys
import tempfile as _tempfile

import numpy as _np

from . import _bcid
from ._bcid import Error, TetMesh, Target, build_info

__version__ = _bcid.__version__
licence = _bcid.licence
__all__ = ["Error", "TetMesh", "Target", "read_mesh", "read_target", "simulate", "register",
           "register_configurations", "evaluate", "Simulation", "Registration", "Configurations",
           "build_info", "licence", "batch"]

_bcid.set_command_line([_sys.executable, *_sys.argv])


def read_mesh(path, length_unit="m"):
    """A tetrahedral mesh from a file (.vtu, .vtk, .msh), in metres."""
    return _bcid.read_mesh(_os.fspath(path), length_unit)


def read_target(path, length_unit="m"):
    """A registration target from a file (surface or point cloud), in metres."""
    return _bcid.read_target(_os.fspath(path), length_unit)


def _as_mesh(obj, what):
    """A TetMesh from a TetMesh, a meshio.Mesh (its tetra cells), a (points, tets) pair or a path."""
    if isinstance(obj, TetMesh):
        return obj
    if isinstance(obj, (str, _os.PathLike)):
        return read_mesh(obj)
    if hasattr(obj, "points") and hasattr(obj, "cells"):  # meshio.Mesh
        tets = [c.data for c in obj.cells if c.type == "tetra"]
        if not tets:
            raise Error(f"{what}: the meshio mesh has no tetra cells")
        return TetMesh(_np.asarray(obj.points, dtype=float)[:, :3], _np.vstack(tets).astype(_np.int32))
    if isinstance(obj, tuple) and len(obj) == 2:
        return TetMesh(_np.asarray(obj[0], dtype=float), _np.asarray(obj[1], dtype=_np.int32))
    raise TypeError(f"{what}: expected a bcid.TetMesh, a meshio.Mesh, (points, tets) or a path, got {type(obj).__name__}")


def _as_target(obj, what):
    """A Target from a Target, a meshio.Mesh (triangles, or points only), an (n, 3) array of
    points, a (points, faces) pair or a path."""
    if isinstance(obj, Target):
        return obj
    if isinstance(obj, (str, _os.PathLike)):
        return read_target(obj)
    empty = _np.zeros((0, 3))
    if hasattr(obj, "points") and hasattr(obj, "cells"):  # meshio.Mesh
        tris = [c.data for c in obj.cells if c.type == "triangle"]
        faces = _np.vstack(tris).astype(_np.int32) if tris else _np.zeros((0, 3), dtype=_np.int32)
        normals = obj.point_data.get("Normals", obj.point_data.get("normal", empty))
        return Target(_np.asarray(obj.points, dtype=float)[:, :3], faces, _np.asarray(normals, dtype=float))
    if isinstance(obj, tuple) and len(obj) == 2:
        return Target(_np.asarray(obj[0], dtype=float), _np.asarray(obj[1], dtype=_np.int32), empty)
    points = _np.asarray(obj, dtype=float)
    if points.ndim == 2 and points.shape[1] == 3:
        return Target(points, _np.zeros((0, 3), dtype=_np.int32), empty)
    raise TypeError(f"{what}: expected a bcid.Target, a meshio.Mesh, points (n, 3), (points, faces) or a path")


def _config(config, what):
    """(JSON text, name, base directory) of a config given as a dict or as a JSON file path."""
    if isinstance(config, (str, _os.PathLike)):
        path = _os.fspath(config)
        try:
            with open(path) as f:
                text = f.read()
        except OSError as e:
            raise Error(f"{path}: cannot open the file ({e.strerror})") from None
        return text, path, _os.path.dirname(path) or "."
    if not isinstance(config, dict):
        raise TypeError(f"{what}: expected a dict or the path of a JSON file, got {type(config).__name__}")
    return _json.dumps(config), what, _os.getcwd()


class _Result:
    """Common parts of a run's result: summary (dict), converged, message."""

    def __init__(self, run):
        self._run = run
        self.summary = _json.loads(run.summary_json)
        self.converged = run.converged
        self.message = run.message

    def _check(self):
        if not self.converged:
            raise Error(f"{self.message}")


class Simulation(_Result):
    """A direct simulation: mesh, positions, displacement, constraint_force, constraint_kind,
    von_mises (nodal, Pa), inverted_elements (tets with det F <= 0 where it ended), warnings,
    summary (as summary.json)."""

    def __init__(self, run):
        super().__init__(run)
        self.mesh = run.mesh
        self.positions = run.positions
        self.displacement = run.displacement
        self.constraint_force = run.constraint_force
        self.constraint_kind = run.constraint_kind
        self.von_mises = run.von_mises
        self.inverted_elements = run.inverted_elements
        self.warnings = list(run.warnings)

    def surface(self):
        """The deformed boundary as a Target (what a second scan would show)."""
        return _boundary(self.mesh.tets, self.positions)

    def write(self, folder):
        """The files bcid simulate writes (deformed.vtu with its arrays)."""
        _write_vtu(_os.path.join(folder, "deformed.vtu"), self.positions, self.mesh.tets,
                   {"displacement": self.displacement, "von_mises": self.von_mises,
                    "constraint_force": self.constraint_force,
                    "constraint_kind": self.constraint_kind.astype(_np.int32)})
        return _os.path.join(folder, "deformed.vtu")

    def __repr__(self):
        return f"<bcid.Simulation: converged {self.converged}, {self.summary.get('iterations')} iterations>"


class Registration(_Result):
    """A registration: source, positions, displacement, constraint_force, force_density,
    von_mises, control_points, control_point_force, resultant, warnings, inverted_elements (tets
    of the registered mesh with det F <= 0), regions (the identified boundary conditions, as
    boundary_conditions.json), summary."""

    def __init__(self, run):
        super().__init__(run)
        self.source = run.source
        self.positions = run.positions
        self.displacement = run.displacement
        self.constraint_force = run.constraint_force
        self.force_density = run.force_density
        self.von_mises = run.von_mises
        self.control_points = run.control_points
        self.control_point_force = run.control_point_force
        self.resultant = run.resultant
        self.warnings = list(run.warnings)
        self.inverted_elements = run.inverted_elements
        self.boundary_conditions = _json.loads(run.boundary_conditions_json)
        self.regions = self.boundary_conditions["regions"]

    def write(self, folder):
        """registered.vtu with its arrays, as bcid register writes it."""
        _write_vtu(_os.path.join(folder, "registered.vtu"), self.positions, self.source.tets,
                   {"displacement": self.displacement, "von_mises": self.von_mises,
                    "constraint_force": self.constraint_force, "force_density": self.force_density})
        return _os.path.join(folder, "registered.vtu")

    def __repr__(self):
        return (f"<bcid.Registration: converged {self.converged}, {len(self.regions)} regions, "
                f"resultant {_np.round(self.resultant, 6).tolist()} N>")


def _boundary(tets, positions):
    faces = {}
    for t in _np.asarray(tets):
        for a, b, c, d in ((t[1], t[2], t[3], t[0]), (t[0], t[3], t[2], t[1]),
                           (t[0], t[1], t[3], t[2]), (t[0], t[2], t[1], t[3])):
            key = tuple(sorted((a, b, c)))
            faces[key] = None if key in faces else (a, b, c)
    tris = _np.array([f for f in faces.values() if f is not None], dtype=_np.int64)
    used, inverse = _np.unique(tris, return_inverse=True)
    return Target(_np.asarray(positions)[used], inverse.reshape(-1, 3).astype(_np.int32), _np.zeros((0, 3)))


def _write_vtu(path, points, tets, point_data):
    import meshio
    meshio.write(path, meshio.Mesh(_np.asarray(points), [("tetra", _np.asarray(tets))],
                                   point_data={k: _np.asarray(v) for k, v in point_data.items()}))


def simulate(scene, mesh=None, out=None, quiet=True):
    """The direct simulation of a scene (a dict with the scene file's keys, or its path).
    `mesh` (TetMesh, meshio.Mesh, (points, tets)) replaces the scene's "mesh" file. `out`: a
    folder to write what bcid simulate writes. Returns a Simulation; raises bcid.Error for bad
    input, and when the solve does not converge (the message says why)."""
    text, name, base = _config(scene, "scene")
    given = None if mesh is None else _as_mesh(mesh, "mesh")
    run = _bcid.simulate(text, name, base, given, None if out is None else _os.fspath(out), quiet)
    result = Simulation(run)
    result._check()
    return result


def register(config, source=None, target=None, out=None, quiet=True):
    """Registers a source mesh onto a target and identifies the boundary conditions. `config`:
    a dict with the registration config's keys (material, gravity, method, ...), or its path;
    `source` and `target` replace its "source" and "target" files (TetMesh / meshio.Mesh /
    (points, tets) / path; Target / meshio.Mesh / points (n, 3) / (points, faces) / path).
    Returns a Registration; raises bcid.Error for bad input or a solve that does not converge.
    A config with "configurations" runs register_configurations (it needs `out`, and its
    targets are given per configuration) and returns a Configurations."""
    text, name, base = _config(config, "config")
    if _bcid.lists_configurations(text, name):
        if source is not None or target is not None:
            raise Error(f"{name}: with 'configurations' the targets are given per configuration; "
                        "source= and target= are not taken")
        return register_configurations(config, out, quiet)
    src = None if source is None else _as_mesh(source, "source")
    tgt = None if target is None else _as_target(target, "target")
    run = _bcid.register(text, name, base, src, tgt, None if out is None else _os.fspath(out), quiet)
    result = Registration(run)
    result._check()
    return result


class Configurations:
    """A run over several configurations (README, Several configurations): summary (the joint
    summary.json), converged, out (its folder), rest (the rest.vtu path with absolute loads, else
    None), and per configuration, by name: folders, summaries (each one's summary.json) and
    boundary_conditions (each one's boundary_conditions.json)."""

    def __init__(self, summary, out):
        self.summary = summary
        self.converged = bool(summary.get("converged"))
        self.message = summary.get("message", "" if self.converged else
                                   "a configuration did not converge (summary says which)")
        self.out = out
        rest = _os.path.join(out, "rest.vtu")
        self.rest = rest if "rest.vtu" in summary.get("outputs", []) else None
        self.folders, self.summaries, self.boundary_conditions = {}, {}, {}
        for c in summary.get("configurations", []):
            name = c["name"]
            folder = _os.path.join(out, name)
            self.folders[name] = folder
            for attr, file in (("summaries", "summary.json"), ("boundary_conditions", "boundary_conditions.json")):
                path = _os.path.join(folder, file)
                if _os.path.exists(path):
                    with open(path) as f:
                        getattr(self, attr)[name] = _json.load(f)

    def __repr__(self):
        return (f"<bcid.Configurations: {len(self.folders)} configurations, loads "
                f"{self.summary.get('loads')}, converged {self.converged}>")


def register_configurations(config, out, quiet=True, report=False):
    """bcid register with a config that lists "configurations" (each a target and its gravity;
    "loads": "change" or "absolute"): writes a folder per configuration and the joint
    summary.json (and rest.vtu with absolute loads) into `out`, as the CLI does. Returns a
    Configurations; raises bcid.Error for bad input or when a configuration does not converge
    (the summary on disk says which)."""
    text, name, base = _config(config, "config")
    if out is None:
        raise Error("several configurations need an output folder (out=...): each writes its own")
    out = _os.fspath(out)
    summary = _json.loads(_bcid.register_configurations(text, name, base, out, quiet, report))
    result = Configurations(summary, out)
    if not result.converged:
        raise Error(result.message)
    return result


def evaluate(truth, registered, out=None, force_threshold=0.05, match_distance=0.002,
             spread_radius=0.002, near_fraction=0.05, data=None, data_length_unit="m",
             data_tolerance=0.02, quiet=True, figures=False):
    """bcid evaluate: the registration scored against the truth. `truth` and `registered` are
    Simulation / Registration results or the paths of deformed.vtu / registered.vtu. Writes
    metrics.json (and with `figures` the static figures of bcid.figures: boxplot.png, forces.png,
    von_mises.png) into `out` (a temporary folder if None) and returns metrics.json as a dict."""
    with _tempfile.TemporaryDirectory() as tmp:
        def path(obj, what):
            if isinstance(obj, (Simulation, Registration)):
                sub = _os.path.join(tmp, what)
                _os.makedirs(sub, exist_ok=True)
                return obj.write(sub)
            return _os.fspath(obj)
        folder = _os.fspath(out) if out is not None else _os.path.join(tmp, "evaluation")
        truth_path, registered_path = path(truth, "truth"), path(registered, "registered")
        _bcid.evaluate(truth_path, registered_path, folder, force_threshold,
                       match_distance, spread_radius, near_fraction,
                       None if data is None else _os.fspath(data), data_length_unit, data_tolerance, quiet)
        with open(_os.path.join(folder, "metrics.json")) as f:
            metrics = _json.load(f)
        if figures:
            from .figures import evaluation_figures
            evaluation_figures(truth_path, registered_path, folder, force_threshold)
        return metrics


def batch(function, cases, client=None):
    """Runs function(case) for every case with Dask (a local cluster of processes unless a
    dask.distributed Client is given: the same code on a cluster scheduler) and returns the
    results in order. A case that raises gives its exception in place of its result. A script
    that calls it keeps the call under `if __name__ == "__main__":` (the local cluster's worker
    processes import the script again)."""
    from ._dask import run_batch
    return run_batch(function, cases, client)
