#!/usr/bin/python3
"""Makes imperfect versions of a target surface for the robustness benchmark (docs/targets.md).

Reads a triangle surface (.stl, ASCII or binary, or any surface meshio reads) and writes one
defect, deterministically for a given --seed:

  holes          removes about --fraction (2 %) of the triangles in small holes: seed triangles
                 each removed with a few edge neighbours (--hole-size), holes kept apart
  flip           reverses --fraction (1 %) of the triangles
  duplicate      appends copies of --fraction (1 %) of the triangles (some rotated or reversed)
  nonmanifold    adds --fins (3) fin triangles on existing edges, their new vertex slightly off
                 the surface (a non-manifold edge each)
  all            holes, flip, duplicate and nonmanifold together (each with its default amount)
  partial        keeps the triangles facing the viewer: normal . --view > 0 (default 0 0 1)
  cloud          the vertices alone, as .xyz (x y z per line)
  cloud-normals  the vertices and their area-weighted unit normals, as .xyz (x y z nx ny nz)

Surfaces are written with meshio (.stl binary unless --ascii); clouds as .xyz text. Prints one
line saying what was done. Run with Debian's /usr/bin/python3 (numpy, meshio).
"""
import argparse
import collections
import sys

import meshio
import numpy as np

SURFACE_MODES = ("holes", "flip", "duplicate", "nonmanifold", "all", "partial")
CLOUD_MODES = ("cloud", "cloud-normals")
DEFAULT_FRACTION = {"holes": 0.02, "flip": 0.01, "duplicate": 0.01}


def read_surface(path):
    mesh = meshio.read(path)
    faces = [c.data for c in mesh.cells if c.type == "triangle"]
    if not faces:
        sys.exit(f"{path}: no triangles")
    return np.asarray(mesh.points[:, :3], dtype=float), np.concatenate(faces).astype(np.int64)


def edge_faces(faces):
    """Map from an undirected edge (a, b), a < b, to the faces using it."""
    edges = collections.defaultdict(list)
    for f, tri in enumerate(faces):
        for k in range(3):
            a, b = int(tri[k]), int(tri[(k + 1) % 3])
            edges[(min(a, b), max(a, b))].append(f)
    return edges


def face_normals(points, faces):
    """Area vectors (twice the area, along the normal) of the faces."""
    p = points[faces]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def make_holes(points, faces, rng, fraction, hole_size):
    """Removes round(fraction F) triangles in edge-connected groups of hole_size that share no
    vertex with one another; returns the faces kept and the number of holes."""
    target = int(round(fraction * len(faces)))
    neighbours = [[] for _ in faces]
    for users in edge_faces(faces).values():
        for f in users:
            neighbours[f].extend(g for g in users if g != f)
    vertex_faces = collections.defaultdict(list)
    for f, tri in enumerate(faces):
        for v in tri:
            vertex_faces[int(v)].append(f)
    blocked = np.zeros(len(faces), dtype=bool)  # removed, or touching a removed face
    removed = np.zeros(len(faces), dtype=bool)
    holes = 0
    for seed in rng.permutation(len(faces)):
        count = int(removed.sum())
        if count >= target:
            break
        if blocked[seed]:
            continue
        group, queue = [], collections.deque([int(seed)])
        while queue and len(group) < min(hole_size, target - count):
            f = queue.popleft()
            if f in group or blocked[f]:
                continue
            group.append(f)
            queue.extend(neighbours[f])
        removed[group] = True
        for f in group:
            for v in faces[f]:
                blocked[vertex_faces[int(v)]] = True
        holes += 1
    return faces[~removed], holes


def flip(faces, rng, fraction):
    chosen = rng.choice(len(faces), size=int(round(fraction * len(faces))), replace=False)
    out = faces.copy()
    out[chosen] = out[chosen][:, [0, 2, 1]]
    return out, len(chosen)


def duplicate(faces, rng, fraction):
    chosen = rng.choice(len(faces), size=int(round(fraction * len(faces))), replace=False)
    copies = faces[chosen].copy()
    for i in range(len(copies)):  # the same vertex set in another order or orientation
        copies[i] = np.roll(copies[i], int(rng.integers(3)))
        if rng.random() < 0.5:
            copies[i] = copies[i][[0, 2, 1]]
    return np.concatenate([faces, copies]), len(chosen)


def add_fins(points, faces, rng, fins):
    """Adds `fins` triangles, each on a distinct manifold edge (no shared vertices), with a new
    vertex above the edge midpoint at 20 % of the edge length along the local normal."""
    normals = face_normals(points, faces)
    manifold = [(e, users) for e, users in edge_faces(faces).items() if len(users) == 2]
    used, new_points, new_faces = set(), [], []
    for i in rng.permutation(len(manifold)):
        if len(new_faces) == fins:
            break
        (a, b), users = manifold[i]
        if a in used or b in used:
            continue
        used.update((a, b))
        n = normals[users].sum(axis=0)
        n /= np.linalg.norm(n)
        length = np.linalg.norm(points[b] - points[a])
        new_points.append(0.5 * (points[a] + points[b]) + 0.2 * length * n)
        new_faces.append([a, b, len(points) + len(new_points) - 1])
    if new_points:
        points = np.concatenate([points, np.array(new_points)])
        faces = np.concatenate([faces, np.array(new_faces, dtype=faces.dtype)])
    return points, faces, len(new_faces)


def partial(points, faces, view):
    view = np.asarray(view, dtype=float)
    keep = face_normals(points, faces) @ view > 0.0
    return faces[keep]


def vertex_normals(points, faces):
    """Area-weighted unit vertex normals (zero rows for vertices of no face)."""
    area = face_normals(points, faces)
    n = np.zeros_like(points)
    for k in range(3):
        np.add.at(n, faces[:, k], area)
    length = np.linalg.norm(n, axis=1)
    return n / np.where(length > 0.0, length, 1.0)[:, None]


def compact(points, faces):
    """Drops the vertices used by no face, renumbering the faces."""
    used = np.unique(faces)
    index = np.full(len(points), -1, dtype=np.int64)
    index[used] = np.arange(len(used))
    return points[used], index[faces]


def write_cloud(path, points, normals=None):
    data = points if normals is None else np.hstack([points, normals])
    np.savetxt(path, data, fmt="%.17g")


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("mode", choices=SURFACE_MODES + CLOUD_MODES)
    parser.add_argument("input", help="the target surface (.stl, or any meshio surface)")
    parser.add_argument("output", help=".stl for surface modes, .xyz for cloud modes")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--fraction", type=float, help="share of the triangles for holes (0.02), "
                        "flip (0.01) or duplicate (0.01)")
    parser.add_argument("--hole-size", type=int, default=4, help="triangles per hole (default 4)")
    parser.add_argument("--fins", type=int, default=3, help="fin triangles (default 3)")
    parser.add_argument("--view", type=float, nargs=3, default=(0.0, 0.0, 1.0),
                        metavar=("X", "Y", "Z"), help="viewer direction of partial (default 0 0 1)")
    parser.add_argument("--ascii", action="store_true", help="write ASCII STL (default binary)")
    args = parser.parse_args(argv)

    cloud = args.mode in CLOUD_MODES
    if cloud != args.output.lower().endswith(".xyz"):
        parser.error(f"mode {args.mode} writes " + (".xyz" if cloud else "a surface, not .xyz"))
    rng = np.random.default_rng(args.seed)
    points, faces = read_surface(args.input)
    n_input = len(faces)

    def fraction(mode):
        return args.fraction if args.fraction is not None and args.mode != "all" else \
            DEFAULT_FRACTION[mode]

    done = []
    if args.mode in ("holes", "all"):
        faces, holes = make_holes(points, faces, rng, fraction("holes"), args.hole_size)
        done.append(f"removed {n_input - len(faces)} triangles in {holes} holes")
    if args.mode in ("flip", "all"):
        faces, count = flip(faces, rng, fraction("flip"))
        done.append(f"flipped {count} triangles")
    if args.mode in ("duplicate", "all"):
        faces, count = duplicate(faces, rng, fraction("duplicate"))
        done.append(f"duplicated {count} triangles")
    if args.mode in ("nonmanifold", "all"):
        points, faces, count = add_fins(points, faces, rng, args.fins)
        done.append(f"added {count} fins")
    if args.mode == "partial":
        faces = partial(points, faces, args.view)
        done.append(f"kept {len(faces)} triangles facing {tuple(args.view)}")
    if args.mode == "partial" or args.mode in CLOUD_MODES:
        points, faces = compact(points, faces)

    if cloud:
        normals = vertex_normals(points, faces) if args.mode == "cloud-normals" else None
        write_cloud(args.output, points, normals)
        done.append(f"{len(points)} points" + (" with normals" if normals is not None else ""))
    else:
        meshio.write(args.output, meshio.Mesh(points, [("triangle", faces)]),
                     **({"binary": not args.ascii} if args.output.lower().endswith(".stl") else {}))
    print(f"{args.mode}: {args.input} ({n_input} triangles) -> {args.output}: " + ", ".join(done))


if __name__ == "__main__":
    main()
