"""Static figures of an evaluation, drawn with matplotlib (Debian python3-matplotlib).

The numbers are bcid's (metrics.json of `bcid evaluate`); this module only draws them. The
interactive figures are the report's (`bcid report`, `--report`); these are for papers and
slides:

- boxplot.png: the nodal von Mises stress error e_i = |s_r - s_t| / s_t in percent (nodes with
  s_t > 0), as the paper's figures 3c and 4c;
- forces.png: the truth boundary surface with the significant nodal forces of the truth (red) and
  of the identification (green) at one scale, as the paper's figures 3b and 4b;
- von_mises.png: the registered boundary surface coloured by nodal von Mises stress, seen from
  above and from below, with a colour bar in Pa.

From a shell, on an evaluation's folder (the meshes are found through its metrics.json):

    /usr/bin/python3 -m bcid.figures out/example/evaluation

or with the meshes given: `--truth T.vtu --registered R.vtu -o DIR [--threshold 0.05]`.
"""
import argparse
import json
import os
import sys

import numpy as np

FIGURES = ("boxplot.png", "forces.png", "von_mises.png")
AZIMUTH_DEG = 30.0
ELEVATION_DEG = 25.0


def _read(path, what):
    import meshio
    try:
        mesh = meshio.read(os.fspath(path))
    except Exception as e:  # meshio raises many types; the message names the file
        raise ValueError(f"{path}: cannot read the {what} ({e})") from None
    tets = [c.data for c in mesh.cells if c.type == "tetra"]
    if not tets:
        raise ValueError(f"{path}: the {what} holds no tetrahedra")
    for name in ("von_mises", "constraint_force"):
        if name not in mesh.point_data:
            raise ValueError(f"{path}: the {what} has no point array '{name}' "
                             "(bcid simulate and bcid register write it)")
    return mesh, np.vstack(tets)


def boundary_faces(tets):
    """The triangles of a tet mesh's boundary (faces used by one tetrahedron), (F x 3)."""
    faces = np.vstack([tets[:, [1, 2, 3]], tets[:, [0, 3, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 1]]])
    _, index, counts = np.unique(np.sort(faces, axis=1), axis=0, return_index=True, return_counts=True)
    return faces[np.sort(index[counts == 1])]


def significant(forces, threshold):
    """Nodes whose force is at least `threshold` times the largest of its field (as metrics.json)."""
    norms = np.linalg.norm(forces, axis=1)
    return np.flatnonzero(norms >= threshold * norms.max()) if norms.max() > 0 else np.array([], int)


def _axes3d(fig, position, points, elevation, title):
    ax = fig.add_subplot(position, projection="3d")
    ax.view_init(elev=elevation, azim=AZIMUTH_DEG)
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, (high - low).max() / 2
    for axis, c in zip("xyz", centre):
        getattr(ax, f"set_{axis}lim")(c - half, c + half)
        getattr(ax, f"set_{axis}label")(f"{axis} (m)")
    ax.set_box_aspect((1, 1, 1))
    ax.set_title(title, fontsize=10)
    return ax


def evaluation_figures(truth, registered, out, threshold=0.05, dpi=120):
    """Draws the three figures of the registration `registered` (registered.vtu) against the
    truth `truth` (deformed.vtu) into folder `out`; returns a dict with the paths and the values
    drawn (`errors_percent`, `truth_significant`, `identified_significant`)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if not 0 < threshold < 1:
        raise ValueError(f"threshold: {threshold} is not in (0, 1)")
    t, tets = _read(truth, "truth")
    r, tets_r = _read(registered, "registered mesh")
    if t.points.shape != r.points.shape or not np.array_equal(tets, tets_r):
        raise ValueError(f"{truth} vs {registered}: not the same mesh ({len(t.points)} and "
                         f"{len(r.points)} nodes)")
    os.makedirs(out, exist_ok=True)
    st, sr = t.point_data["von_mises"].ravel(), r.point_data["von_mises"].ravel()
    ft, fr = t.point_data["constraint_force"], r.point_data["constraint_force"]
    faces = boundary_faces(tets)
    paths = {name: os.path.join(out, name) for name in FIGURES}

    # Box plot of e_i in percent.
    positive = st > 0
    errors = 100 * np.abs(sr[positive] - st[positive]) / st[positive]
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.boxplot(errors, whis=1.5, widths=0.5)
    ax.set_xticks([1], [f"nodes with s_t > 0 ({errors.size})"])
    ax.set_ylabel("relative error e (%)")
    ax.set_title("Nodal von Mises stress error of the registration\n"
                 "e = |s_r - s_t| / s_t", fontsize=11)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(paths["boxplot.png"], dpi=dpi)
    plt.close(fig)

    # Forces on the truth surface, both fields at one scale.
    xt, xr = t.points[:, :3], r.points[:, :3]
    ts, ids = significant(ft, threshold), significant(fr, threshold)
    largest = max(np.linalg.norm(ft, axis=1).max(), np.linalg.norm(fr, axis=1).max(), 1e-300)
    scale = 0.15 * np.linalg.norm(xt.max(axis=0) - xt.min(axis=0)) / largest
    fig = plt.figure(figsize=(8, 6.5))
    ax = _axes3d(fig, 111, xt, ELEVATION_DEG,
                 f"Boundary forces: truth (red, {ts.size} nodes) and identified (green, {ids.size} nodes)\n"
                 f"nodal forces >= {100 * threshold:g} % of the largest of their field")
    ax.add_collection3d(Poly3DCollection(xt[faces], facecolor=(0.7, 0.7, 0.75, 0.15),
                                         edgecolor=(0.4, 0.4, 0.45, 0.1), linewidths=0.2))
    for nodes, x, f, colour in ((ts, xt, ft, "tab:red"), (ids, xr, fr, "tab:green")):
        if nodes.size:
            ax.quiver(*x[nodes].T, *(scale * f[nodes]).T, color=colour, linewidth=0.8,
                      arrow_length_ratio=0.25)
    fig.tight_layout()
    fig.savefig(paths["forces.png"], dpi=dpi)
    plt.close(fig)

    # von Mises stress of the registered surface, from above and below.
    face_stress = sr[faces].mean(axis=1)
    norm = matplotlib.colors.Normalize(vmin=0, vmax=max(face_stress.max(), 1e-300))
    colours = matplotlib.colormaps["viridis"](norm(face_stress))
    fig = plt.figure(figsize=(11, 5.5))
    for position, elevation, label in ((121, ELEVATION_DEG, "seen from above"),
                                       (122, -ELEVATION_DEG, "seen from below")):
        ax = _axes3d(fig, position, xr, elevation, label)
        ax.add_collection3d(Poly3DCollection(xr[faces], facecolors=colours, edgecolor="none"))
    bar = fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=fig.axes,
                       shrink=0.7, pad=0.08)
    bar.set_label("von Mises stress (Pa)")
    fig.suptitle(f"von Mises stress of the registered mesh (max {face_stress.max():.4g} Pa on the "
                 "surface, face means)", fontsize=11)
    fig.savefig(paths["von_mises.png"], dpi=dpi)
    plt.close(fig)
    return {"paths": paths, "errors_percent": errors, "truth_significant": ts,
            "identified_significant": ids}


def _from_metrics(folder):
    """truth, registered and threshold of an evaluation folder's metrics.json (relative paths
    taken from the folder the evaluation ran in)."""
    path = os.path.join(folder, "metrics.json")
    try:
        with open(path) as f:
            metrics = json.load(f)
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: cannot read the evaluation's metrics ({e})") from None
    cwd = metrics.get("run", {}).get("working_directory", os.getcwd())
    meshes = [p if os.path.isabs(p) else os.path.join(cwd, p)
              for p in (metrics["truth"], metrics["registered"])]
    return meshes[0], meshes[1], metrics["forces"]["threshold_fraction"]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m bcid.figures", description=__doc__.split("\n\n")[0])
    parser.add_argument("evaluation", nargs="?", help="an evaluation's folder (metrics.json): figures written there")
    parser.add_argument("--truth", help="the truth's deformed.vtu")
    parser.add_argument("--registered", help="the registration's registered.vtu")
    parser.add_argument("-o", "--out", help="folder of the figures")
    parser.add_argument("--threshold", type=float, default=None, help="significant force fraction (0.05)")
    args = parser.parse_args(argv)
    try:
        if args.evaluation:
            truth, registered, threshold = _from_metrics(args.evaluation)
            out = args.out or args.evaluation
        elif args.truth and args.registered and args.out:
            truth, registered, threshold, out = args.truth, args.registered, 0.05, args.out
        else:
            parser.error("give an evaluation's folder, or --truth, --registered and --out")
        if args.threshold is not None:
            threshold = args.threshold
        drawn = evaluation_figures(truth, registered, out, threshold)
    except ValueError as e:
        print(f"bcid.figures: error: {e}", file=sys.stderr)
        return 1
    print("wrote " + ", ".join(drawn["paths"].values()), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
