#!/usr/bin/python3
"""Targets coarser than the FE surface: the paper's two scenarios registered onto surfaces with
fewer vertices than the FE surface has nodes, with and without rows for the FE surface nodes
that no control point binds near (`fill_uncovered_nodes`), scored by `bcid evaluate`.
Targets: the truth's surface sampled on the boundary of a coarser beam (each coarse node moved
by the truth's displacement interpolated in the fine tetrahedron holding it: vertices on the
truth's surface, triangles its chords), and the truth's surface.stl decimated by half with VTK's
vtkDecimatePro (vertices kept where they were, irregular triangles). Prints the table and writes
it into bench/RESULTS.md. Usage: bench/coarse_targets.py [--bcid build/bcid] [--out DIR]"""
import argparse
import json
import os
import sys

import meshio
import numpy as np

from results_block import write_block
from study import run, score

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = {1: "beam-fixed-both-ends.json", 2: "beam-on-plane-with-cube.json"}
GRIDS = [(4, 4, 16), (5, 5, 10), (4, 4, 8)]


def boundary_faces(tets):
    count, orient = {}, {}
    for tet in tets:
        for f in ((0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)):
            tri = tuple(int(tet[k]) for k in f)
            key = tuple(sorted(tri))
            count[key] = count.get(key, 0) + 1
            orient[key] = tri
    return [orient[k] for k, c in count.items() if c == 1]


def grid_target(truth_vtu, bcid, nodes, out):
    """The truth's surface sampled on the boundary of a coarser beam (see the module text)."""
    coarse_file = out + ".beam.vtu"
    run([bcid, "mesh", "beam", "--nodes", *map(str, nodes), "-o", coarse_file])
    fine, coarse = meshio.read(truth_vtu), meshio.read(coarse_file)
    u = fine.point_data["displacement"]
    x = fine.points - u
    tets = fine.cells_dict["tetra"]
    corners = x[tets]
    inverse = np.linalg.inv(np.stack([corners[:, k] - corners[:, 0] for k in (1, 2, 3)], axis=2))
    faces = boundary_faces(coarse.cells_dict["tetra"])
    used = sorted({v for f in faces for v in f})
    index = {v: i for i, v in enumerate(used)}
    points = np.empty((len(used), 3))
    for i, v in enumerate(used):
        y = coarse.points[v]
        l = np.einsum("tij,tj->ti", inverse, y - corners[:, 0])
        w = np.concatenate([1.0 - l.sum(1, keepdims=True), l], axis=1)
        t = int(np.argmax(w.min(1)))
        if w[t].min() < -1e-9:
            sys.exit(f"coarse node {v} lies outside the fine mesh")
        points[i] = y + w[t] @ u[tets[t]]
    meshio.write(out, meshio.Mesh(points, [("triangle", np.array([[index[v] for v in f] for f in faces]))]))


def decimated_target(surface_stl, out):
    """The truth's surface.stl with half its vertices removed by vtkDecimatePro (python3-vtk9)."""
    import vtk  # only here: the grid targets need no VTK
    reader = vtk.vtkSTLReader()
    reader.SetFileName(surface_stl)
    clean = vtk.vtkCleanPolyData()
    clean.SetInputConnection(reader.GetOutputPort())
    decimate = vtk.vtkDecimatePro()
    decimate.SetInputConnection(clean.GetOutputPort())
    decimate.SetTargetReduction(0.5)
    decimate.PreserveTopologyOn()
    decimate.SetFeatureAngle(30)
    decimate.SplittingOff()
    writer = vtk.vtkSTLWriter()
    writer.SetFileName(out)
    writer.SetInputConnection(decimate.GetOutputPort())
    writer.SetFileTypeToBinary()
    writer.Write()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "coarse_targets"))
    args = parser.parse_args()
    lines = ["| scenario | target | vertices (FE surface: 632) | held uncovered nodes | von Mises error mean / max | "
             "localisation P / R | held uncovered nodes: none |", "|---|---|---|---|---|---|---|"]
    for scenario in (1, 2):
        base = os.path.join(args.out, f"scenario{scenario}")
        truth = os.path.join(base, "truth")
        run([args.bcid, "simulate", os.path.join(ROOT, "examples", SCENES[scenario]), "--out", truth, "-q"])
        targets = []
        for nodes in GRIDS:
            name = "x".join(map(str, nodes))
            path = os.path.join(base, f"grid_{name}.stl")
            grid_target(os.path.join(truth, "deformed.vtu"), args.bcid, nodes, path)
            targets.append((f"on a {name} beam's surface", path))
        path = os.path.join(base, "decimated.stl")
        decimated_target(os.path.join(truth, "surface.stl"), path)
        targets.append(("surface.stl decimated by half (vtkDecimatePro)", path))
        for label, target in targets:
            cells = []
            for fill in (True, False):
                tag = f"{os.path.splitext(os.path.basename(target))[0]}_{'fill' if fill else 'nofill'}"
                config = os.path.join(base, tag + ".json")
                with open(config, "w") as f:
                    json.dump({"source": os.path.join(ROOT, "examples", "beam.vtu"), "target": target,
                               "material": {"young_modulus": 5000, "poisson_ratio": 0.45, "density": 1000},
                               "gravity": [0, -9.81, 0], "fill_uncovered_nodes": fill}, f)
                reg, ev = os.path.join(base, tag), os.path.join(base, tag + "_eval")
                run([args.bcid, "register", config, "--out", reg, "-q"])
                s, m = score(args.bcid, truth, reg, ev)
                vm, loc = m["von_mises_rel_error"], m["forces"]["localisation"]
                cells.append((s, f"{100 * vm['mean']:.1f} % / {100 * vm['max']:.0f} %",
                              f"{loc['precision']:.2f} / {loc['recall']:.2f}"))
            (s, err, loc), (_, err_off, loc_off) = cells
            lines.append(f"| {scenario} | {label} | {s['control_points']} | {s['uncovered_fe_nodes']} | {err} | {loc} | "
                         f"{err_off}, P / R {loc_off} |")
    table = "\n".join(lines)
    print(table)
    write_block("coarse targets", "Targets coarser than the FE surface (bench/coarse_targets.py)", table)


if __name__ == "__main__":
    main()
