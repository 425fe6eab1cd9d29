#!/usr/bin/env python3
"""Several configurations (README, Several configurations): the rest shape and each
configuration's absolute boundary forces from three loaded configurations, against the truth.

The truth (bcid simulate, from the rest shape): the paper's beam held on one end face in all
three configurations, gravity turned by 0, 90 and 180 degrees about the long axis, and in the
first a plane under the free end that it rests on. The source is the first configuration's
deformed mesh (a loaded scan, no rest shape known); the targets are the three deformed
surfaces. bcid register with loads: absolute estimates the rest shape and the forces; each
configuration is then compared with its truth (bcid evaluate).

    /usr/bin/python3 bench/configurations.py --bcid build/bcid [--out out/configurations] [--young 500000]
        [--identification regularised] [--hold-unmoved TOL]
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

# Gravity turned by 0, 90 and 180 degrees about each organ's long axis; one held patch; a plane
# under the organ in the first configuration.
ORGANS = {
    "beam": {  # the paper's beam (long axis z), held on its end face z = 0
        "mesh": ("examples", "beam.vtu"), "length_unit": "m",
        "gravity": {"0deg": [0.0, -9.81, 0.0], "90deg": [-9.81, 0.0, 0.0], "180deg": [0.0, 9.81, 0.0]},
        "fixed": {"box": {"min": [-1, -1, -1e-9], "max": [1, 1, 1e-9]}},
        "plane": {"point": [0, -0.0015, 0], "normal": [0, 1, 0]},
        "young": [500000.0, 100000.0],
    },
    "liver": {  # SOFA's liver (cm; long axis x), held on its top (y >= 4.6 cm)
        "mesh": ("shared", "sofa", "liver.msh"), "length_unit": "cm",
        "gravity": {"0deg": [0.0, -9.81, 0.0], "90deg": [0.0, 0.0, -9.81], "180deg": [0.0, 9.81, 0.0]},
        "fixed": {"half_space": {"point": [0, 4.6, 0], "normal": [0, -1, 0]}},
        "plane": {"point": [0, 0.19, 0], "normal": [0, 1, 0]},
        "young": [20000.0],
    },
}
GRAVITY = ORGANS["beam"]["gravity"]
HOLD_UNMOVED = 0.0  # --hold-unmoved: the registrations' hold_unmoved (m)


def run(bcid, *args, check=True):
    r = subprocess.run([bcid, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        sys.exit(f"bcid {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stderr}")
    return r


def mesh_path(source_dir, organ):
    where = ORGANS[organ]["mesh"]
    if where[0] == "shared":
        return os.path.join(source_dir, "..", "shared", "data", *where[1:])
    return os.path.join(source_dir, *where)


def truth(bcid, source_dir, out, young, organ):
    """The three configurations simulated from the rest shape; returns their folders."""
    import meshio
    o = ORGANS[organ]
    folders = {}
    for i, (name, g) in enumerate(o["gravity"].items()):
        scene = {
            "mesh": os.path.abspath(mesh_path(source_dir, organ)),
            "length_unit": o["length_unit"],
            "material": {"young_modulus": young, "poisson_ratio": 0.45, "density": 1000.0},
            "gravity": g,
            "fixed": [o["fixed"]],
            "solver": {"max_iterations": 50, "relative_tolerance": 1e-10},
        }
        if i == 0:  # a plane under the organ
            scene["obstacles"] = [{"plane": o["plane"]}]
        path = os.path.join(out, f"truth-{name}.json")
        with open(path, "w") as f:
            json.dump(scene, f)
        folders[name] = os.path.join(out, f"truth-{name}")
        run(bcid, "simulate", path, "--out", folders[name], "-q")
    first = meshio.read(os.path.join(folders["0deg"], "deformed.vtu"))
    meshio.write(os.path.join(out, "source.vtu"), meshio.Mesh(first.points, first.cells))
    rest = meshio.read(os.path.join(folders["0deg"], "deformed.vtu"))
    rest_points = rest.points - rest.point_data["displacement"]  # the rest shape in metres
    fixed = rest.point_data["constraint_kind"] == 1
    return folders, rest_points, fixed


def surface_distance(points, surface_vtu):
    """Mean distance (m) of `points` to the triangles of a surface .vtu (VTK's cell locator)."""
    import vtk
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(surface_vtu)
    reader.Update()
    locator = vtk.vtkCellLocator()
    locator.SetDataSet(reader.GetOutput())
    locator.BuildLocator()
    closest, cell, sub, d2 = [0.0, 0.0, 0.0], vtk.reference(0), vtk.reference(0), vtk.reference(0.0)
    total = 0.0
    for p in points:
        locator.FindClosestPoint(list(map(float, p)), closest, cell, sub, d2)
        total += float(d2) ** 0.5
    return total / len(points)


def boundary_nodes(mesh):
    tets = mesh.cells_dict["tetra"]
    faces = np.sort(np.concatenate([tets[:, [0, 1, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 3]], tets[:, [1, 2, 3]]]), axis=1)
    unique, count = np.unique(faces, axis=0, return_counts=True)
    return np.unique(unique[count == 1])


def prediction(bcid, out, folders, young, organ, identification=None):
    """Identified from the first two configurations, the third predicted, against its truth."""
    import meshio
    GRAVITY = ORGANS[organ]["gravity"]
    names = list(GRAVITY)
    config = {
        "source": "source.vtu",
        "material": {"young_modulus": young, "poisson_ratio": 0.45, "density": 1000.0},
        "loads": "absolute",
        **({"identification": identification} if identification else {}),
        **({"hold_unmoved": HOLD_UNMOVED} if HOLD_UNMOVED else {}),
        "configurations": [{"name": n, "target": os.path.join(folders[n], "surface.vtu"), "gravity": GRAVITY[n]}
                           for n in names[:2]],
    }
    with open(os.path.join(out, "two.json"), "w") as f:
        json.dump(config, f, indent=2)
    run(bcid, "register", os.path.join(out, "two.json"), "--out", os.path.join(out, "two"), "-q")
    run(bcid, "predict", "--identified", os.path.join(out, "two"), "--gravity", *GRAVITY[names[2]], "--out",
        os.path.join(out, "predicted"), "-q")
    # The baseline: the loaded source as the rest shape, held on the largest region identified by
    # the change of loads onto the second configuration, loaded by the change of gravity.
    config["loads"] = "change"
    with open(os.path.join(out, "two-change.json"), "w") as f:
        json.dump(config, f, indent=2)
    run(bcid, "register", os.path.join(out, "two-change.json"), "--out", os.path.join(out, "two-change"), "-q")
    with open(os.path.join(out, "two-change", names[1], "boundary_conditions.json")) as f:
        regions = json.load(f)["regions"]
    largest = max(regions, key=lambda g: g["area_m2"])
    change = (np.array(GRAVITY[names[2]]) - np.array(GRAVITY[names[0]])).tolist()
    scene = {"mesh": "source.vtu", "material": config["material"], "gravity": change,
             "fixed": [{"nodes": largest["node_ids"]}]}
    with open(os.path.join(out, "baseline.json"), "w") as f:
        json.dump(scene, f)
    run(bcid, "simulate", os.path.join(out, "baseline.json"), "--out", os.path.join(out, "baseline"), "-q")
    truth3 = os.path.join(folders[names[2]], "surface.vtu")
    first = meshio.read(os.path.join(folders[names[0]], "deformed.vtu"))
    nodes = boundary_nodes(first)
    reference = surface_distance(first.points[nodes], truth3)
    predicted = meshio.read(os.path.join(out, "predicted", "deformed.vtu")).points[nodes]
    baseline = meshio.read(os.path.join(out, "baseline", "deformed.vtu")).points[nodes]
    return {"distance_1_to_3_m": reference, "predicted_to_3_m": surface_distance(predicted, truth3),
            "baseline_to_3_m": surface_distance(baseline, truth3),
            "predicted_fraction": surface_distance(predicted, truth3) / reference,
            "baseline_fraction": surface_distance(baseline, truth3) / reference}


def case(bcid, source_dir, out, young, organ="beam", identification=None):
    import meshio
    os.makedirs(out, exist_ok=True)
    GRAVITY = ORGANS[organ]["gravity"]
    folders, rest_true, fixed_true = truth(bcid, source_dir, out, young, organ)
    config = {
        "source": "source.vtu",
        "material": {"young_modulus": young, "poisson_ratio": 0.45, "density": 1000.0},
        "loads": "absolute",
        **({"identification": identification} if identification else {}),
        **({"hold_unmoved": HOLD_UNMOVED} if HOLD_UNMOVED else {}),
        "configurations": [{"name": n, "target": os.path.join(folders[n], "surface.vtu"), "gravity": g}
                           for n, g in GRAVITY.items()],
    }
    with open(os.path.join(out, "configurations.json"), "w") as f:
        json.dump(config, f, indent=2)
    reg = os.path.join(out, "registered")
    run(bcid, "register", os.path.join(out, "configurations.json"), "--out", reg, "-q")
    with open(os.path.join(reg, "summary.json")) as f:
        summary = json.load(f)
    rest = meshio.read(os.path.join(reg, "rest.vtu")).points
    shapes = {n: meshio.read(os.path.join(folders[n], "deformed.vtu")).points for n in GRAVITY}
    between = max(np.linalg.norm(shapes[a] - shapes[b], axis=1).max() for a in GRAVITY for b in GRAVITY)
    row = {"organ": organ, "E_Pa": young, "largest_displacement_between_configurations_m": float(between),
           "rest_error_max_m": float(np.linalg.norm(rest - rest_true, axis=1).max()),
           "source_to_rest_max_m": float(np.linalg.norm(shapes["0deg"] - rest_true, axis=1).max()),
           "rest_iterations": summary["absolute"]["rest_iterations"], "configurations": {}}
    row["rest_error_fraction"] = row["rest_error_max_m"] / between
    for c in summary["configurations"]:
        name = c["name"]
        ev = os.path.join(out, f"evaluation-{name}")
        run(bcid, "evaluate", "--truth", os.path.join(folders[name], "deformed.vtu"), "--registered",
            os.path.join(reg, name, "registered.vtu"), "--out", ev, "-q")
        with open(os.path.join(ev, "summary.json")) as f:
            e = json.load(f)
        registered = meshio.read(os.path.join(reg, name, "registered.vtu"))
        force = np.linalg.norm(registered.point_data["constraint_force"], axis=1)
        row["configurations"][name] = {
            "converged": c["converged"],
            "balance_rel_error": c["balance_rel_error"],
            "precision": e["localisation_precision"], "recall": e["localisation_recall"],
            "force_on_fixed_patch": float(force[fixed_true].sum() / force.sum()),
            "fixed_patch_found": bool((force[fixed_true] >= 0.05 * force.max()).mean() > 0.5),
        }
    row["prediction"] = prediction(bcid, out, folders, young, organ, identification)
    return row


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bcid", default="build/bcid")
    parser.add_argument("--source", default=os.path.join(os.path.dirname(__file__), ".."))
    parser.add_argument("--out", default="out/configurations")
    parser.add_argument("--organ", choices=sorted(ORGANS), nargs="*", default=sorted(ORGANS))
    parser.add_argument("--young", type=float, nargs="*", help="Young's moduli (Pa; default: each organ's)")
    parser.add_argument("--identification", choices=("exact", "regularised"),
                        help="the registrations' identification (default: bcid's, exact)")
    parser.add_argument("--hold-unmoved", type=float, default=0.0, help="the registrations' hold_unmoved (m)")
    args = parser.parse_args()
    # The scenes written under --out name their files relative to themselves: an absolute --out
    # keeps a relative one (the default) from being taken twice.
    args.out = os.path.abspath(args.out)
    global HOLD_UNMOVED
    HOLD_UNMOVED = args.hold_unmoved
    rows = [case(args.bcid, args.source, os.path.join(args.out, f"{organ}-E{int(e)}"), e, organ, args.identification)
            for organ in args.organ for e in (args.young or ORGANS[organ]["young"])]
    print(json.dumps(rows, indent=2))
    with open(os.path.join(args.out, "table.json"), "w") as f:
        json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
