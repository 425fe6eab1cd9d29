#!/usr/bin/python3
"""The paper's liver experiment, end to end, as a user with two scans would run it.

Part 1 makes the scans (the truth, then forgotten): the SOFA liver's smooth surface is meshed at
rest; a CT-like image of the liver at rest (tissue, vessels as bright tubes, noise) is made on a
1 mm grid; the liver is simulated supine (gravity posterior, resting on a spine-like obstacle)
and on its flank (gravity turned by 90 degrees about the long axis, resting on three ribs), held
in both on the same small patch (the vena cava and its ligaments); each shape is voxelized into
a label image and the rest CT warped onto it.

Part 2 uses the two scans only: the flank labels give the target surface (bcid surface), the
supine labels the source mesh (bcid mesh image, about 6500 tetrahedra), the supine shape is
registered onto the flank surface with the change of loads (bcid register --gravity-source),
and the supine CT and labels are warped into the flank configuration (bcid warp). Printed: Dice
of the labels before and after, the balance of the identified forces against the change of
the gravity load m (g_flank - g_supine), the share of the identified force within 1 cm of the
true contact regions (spine, ribs, held patch), and forces.png.

    /usr/bin/python3 examples/liver-supine-to-flank/run.py [--bcid build/bcid] [--out out/liver]
        [--identification exact|regularised] [--noise-level SIGMA] [--noise-selection discrepancy|plateau]
        [--hold-unmoved TOL]
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
G = 9.81
MATERIAL = {"young_modulus": 12000.0, "poisson_ratio": 0.45, "density": 1060.0}
SCALE = 3.0                           # the SOFA liver (6.5 cm) to a pig's (about 20 cm)
G_SUPINE = np.array([0.0, -G, 0.0])   # posterior is -y in this frame
G_FLANK = np.array([0.0, 0.0, -G])    # turned by 90 degrees about the long axis (x)
VOXEL = 0.002                         # m
NEAR = 0.01                           # m: "within 1 cm of the true contact regions"



def bcid(*args, quiet=True):
    cmd = [ARGS.bcid, *map(str, args)] + (["-q"] if quiet else [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stderr}")
    return r


def path(name):
    return os.path.join(ARGS.out, name)


def write_nrrd(name, values, origin, spacing=VOXEL, labels=False):
    """values[i, j, k] on an axis-aligned grid (LPS, mm on disk)."""
    nx, ny, nz = values.shape
    header = ("NRRD0004\ntype: %s\ndimension: 3\nspace: left-posterior-superior\n"
              "sizes: %d %d %d\nspace directions: (%r,0,0) (0,%r,0) (0,0,%r)\nkinds: domain domain domain\n"
              "endian: little\nencoding: raw\nspace origin: (%r,%r,%r)\n\n"
              % ("short" if labels else "float", nx, ny, nz, 1e3 * spacing, 1e3 * spacing, 1e3 * spacing,
                 *(1e3 * np.asarray(origin))))
    with open(path(name), "wb") as f:
        f.write(header.encode())
        f.write(np.asarray(values, "<i2" if labels else "<f4").transpose(2, 1, 0).tobytes())


def read_nrrd(name):
    import gzip
    with open(path(name), "rb") as f:
        head, body = f.read().split(b"\n\n", 1)
    fields = dict(l.split(": ", 1) for l in head.decode().splitlines()[1:] if ": " in l)
    sizes = [int(n) for n in fields["sizes"].split()]
    if fields["encoding"] in ("gzip", "gz"):
        body = gzip.decompress(body)
    dtype = "<f4" if fields["type"] == "float" else "<i2"
    return np.frombuffer(body, dtype).reshape(sizes[::-1]).transpose(2, 1, 0).astype(float)


def scene(name, gravity, obstacles, fixed):
    s = {"mesh": "rest.vtu", "material": MATERIAL, "gravity": list(gravity),
         "fixed": [fixed], "obstacles": obstacles,
         "solver": {"max_iterations": 100, "relative_tolerance": 1e-9}}
    with open(path(name + ".json"), "w") as f:
        json.dump(s, f, indent=1)
    bcid("simulate", path(name + ".json"), "--out", path(name))


def main():
    import meshio
    start = time.time()
    os.makedirs(ARGS.out, exist_ok=True)
    # The SOFA liver's smooth surface (cm), scaled to a pig's liver.
    data = path("liver.obj")
    with open(os.path.join(ARGS.data, "liver-smooth.obj")) as f, open(data, "w") as out:
        for line in f:
            if line.startswith("v "):
                out.write("v %r %r %r\n" % tuple(SCALE * float(c) for c in line.split()[1:4]))
            elif line.startswith("f "):  # vertex indices only (the file's normals are not kept)
                out.write("f " + " ".join(c.split("/")[0] for c in line.split()[1:]) + "\n")

    # ---- Part 1: the truth (then forgotten) ----
    bcid("mesh", "surface", data, "--surface-length-unit", "cm", "-o", path("rest.vtu"),
         "--target-elements", 8000)
    rest = meshio.read(path("rest.vtu"))
    x = rest.points
    lo, hi = x.min(axis=0), x.max(axis=0)
    # The held patch (the vena cava and its ligaments): the boundary nodes within 4 cm of the
    # boundary node nearest to the middle of the superior-posterior edge.
    centre = (lo + hi) / 2
    size = hi - lo
    tets = rest.cells_dict["tetra"]
    faces = np.sort(np.vstack([tets[:, [1, 2, 3]], tets[:, [0, 3, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 1]]]), axis=1)
    unique, counts = np.unique(faces, axis=0, return_counts=True)
    boundary = np.unique(unique[counts == 1])
    anchor = boundary[np.argmin(np.linalg.norm(x[boundary] - [centre[0], centre[1], hi[2]], axis=1))]
    held = boundary[np.linalg.norm(x[boundary] - x[anchor], axis=1) <= 0.04]
    fixed = {"nodes": held.tolist()}
    # Supine: resting on the spine, a plane just under the lowest (posterior) point.
    spine = [{"plane": {"point": [0, lo[1] - 0.0005, 0], "normal": [0, 1, 0]}}]
    # Flank: three ribs under the lowest point in z, spread along x (balls: smooth contacts).
    rib = 0.03
    ribs = [{"sphere": {"center": [lo[0] + f * size[0], centre[1], lo[2] - rib - 0.001], "radius": rib}}
            for f in (0.3, 0.5, 0.7)]
    scene("supine_truth", G_SUPINE, spine, fixed)
    scene("flank_truth", G_FLANK, ribs, fixed)
    truth = {k: meshio.read(path(f"{k}_truth/deformed.vtu")) for k in ("supine", "flank")}

    # One 1 mm grid around every configuration, with a margin.
    every = np.vstack([rest.points] + [t.points for t in truth.values()])
    origin = every.min(axis=0) - 0.02
    shape = np.ceil((every.max(axis=0) + 0.02 - origin) / VOXEL).astype(int) + 1
    write_nrrd("grid.nrrd", np.zeros(shape), origin)
    # The rest CT: tissue 60 HU over a 0 HU background, three vessels (tubes of 130 HU), noise.
    bcid("voxelize", path("rest.vtu"), "--like", path("grid.nrrd"), "-o", path("rest_labels.nrrd"))
    labels = read_nrrd("rest_labels.nrrd")
    ii = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1) * VOXEL + origin
    ct = 60.0 * labels
    rng = np.random.default_rng(7)
    for _ in range(3):
        a, b = rest.points[rng.integers(len(rest.points))], rest.points[rng.integers(len(rest.points))]
        d = b - a
        t = np.clip(np.einsum("...k,k->...", ii - a, d) / d.dot(d), 0, 1)
        r = np.linalg.norm(ii - (a + t[..., None] * d), axis=-1)
        ct += 70.0 * labels * (r < 0.005)
    write_nrrd("rest_ct.nrrd", ct, origin)
    for k in ("supine", "flank"):
        bcid("voxelize", path(f"{k}_truth/deformed.vtu"), "--like", path("grid.nrrd"), "-o", path(f"{k}_labels.nrrd"))
        bcid("warp", "--source-mesh", path("rest.vtu"), "--registered", path(f"{k}_truth/deformed.vtu"),
             "--image", path("rest_ct.nrrd"), "--reference", path("grid.nrrd"), "-o", path(f"{k}_ct_clean.nrrd"))
        noisy = read_nrrd(f"{k}_ct_clean.nrrd") + rng.normal(0.0, 8.0, shape)
        write_nrrd(f"{k}_ct.nrrd", noisy, origin)

    # ---- Part 2: two scans, nothing else ----
    t2 = time.time()
    bcid("surface", path("flank_labels.nrrd"), "--label", 1, "-o", path("flank.stl"),
         "--summary", path("flank_surface.json"))
    bcid("mesh", "image", path("supine_labels.nrrd"), "--label", 1, "-o", path("supine.vtu"),
         "--target-elements", 6500, "--summary", path("supine_mesh.json"))
    t_register = time.time()
    bcid("register", "--source", path("supine.vtu"), "--target", path("flank.stl"),
         "--young-modulus", MATERIAL["young_modulus"], "--poisson-ratio", MATERIAL["poisson_ratio"],
         "--density", MATERIAL["density"], "--gravity", *G_FLANK, "--gravity-source", *G_SUPINE,
         "--identification", ARGS.identification,
         *(["--noise-level", ARGS.noise_level] if ARGS.noise_level is not None else []),
         *(["--noise-selection", ARGS.noise_selection] if ARGS.noise_selection else []),
         *(["--hold-unmoved", ARGS.hold_unmoved] if ARGS.hold_unmoved else []),
         "--out", path("registered"))
    t_registered = time.time()
    for image, extra in (("supine_ct.nrrd", []), ("supine_labels.nrrd", ["--labels"])):
        bcid("warp", "--source-mesh", path("supine.vtu"), "--registered", path("registered/registered.vtu"),
             "--image", path(image), "--reference", path("flank_ct.nrrd"), "-o", path("warped_" + image), *extra)
    dice = {name: json.loads(bcid("dice", path(a), path("flank_labels.nrrd"), "--label", 1, "--json", quiet=False).stdout)["dice"]
            for name, a in (("before", "supine_labels.nrrd"), ("after", "warped_supine_labels.nrrd"))}

    # ---- Scoring against the forgotten truth ----
    reg = meshio.read(path("registered/registered.vtu"))
    with open(path("registered/summary.json")) as f:
        summary = json.load(f)
    f_id = reg.point_data["constraint_force"]
    kinds = [t.point_data["constraint_kind"].ravel() for t in truth.values()]
    change = truth["flank"].point_data["constraint_force"] - truth["supine"].point_data["constraint_force"]
    held = (kinds[0] > 0) | (kinds[1] > 0)
    true_points = truth["flank"].points[held]  # every node constrained in either scan, where it is now
    d = np.array([np.linalg.norm(true_points - p, axis=1).min() for p in reg.points])
    magnitude = np.linalg.norm(f_id, axis=1)
    near = float(magnitude[d <= NEAR].sum() / magnitude.sum())
    mass = float(summary["total_weight_N"] / np.linalg.norm(G_FLANK - G_SUPINE))
    expected = mass * (G_FLANK - G_SUPINE)
    balance = float(np.linalg.norm(f_id.sum(axis=0) + expected) / np.linalg.norm(expected))
    balance_truth = float(np.linalg.norm(change.sum(axis=0) + expected) / np.linalg.norm(expected))
    true_change = -change.sum(axis=0)  # m_true (g_flank - g_supine): the truth's change of load
    balance_vs_truth = float(np.linalg.norm(f_id.sum(axis=0) - change.sum(axis=0)) / np.linalg.norm(true_change))
    result = {
        "dice_before": dice["before"], "dice_after": dice["after"],
        "identified_resultant_N": f_id.sum(axis=0).tolist(),
        "gravity_change_load_N": (-expected).tolist(),
        "balance_rel_error_own_mass": balance,
        "balance_rel_error_vs_true_load": balance_vs_truth,
        "truth_balance_rel_error": balance_truth,
        "force_within_1cm_of_true_contacts": near,
        "source_tetrahedra": int(len(meshio.read(path("supine.vtu")).cells_dict["tetra"])),
        "registration_converged": summary["converged"],
        "identification": ARGS.identification,
        "noise_level_m": (summary.get("regularised") or {}).get("noise_level_m"),
        "noise_selection": ARGS.noise_selection or "discrepancy",
        "hold_unmoved_m": ARGS.hold_unmoved or 0.0, "held_unmoved_nodes": summary.get("held_unmoved_nodes", 0),
        "warnings": summary.get("warnings", []),
        "time_registration_s": t_registered - t_register,
        "time_total_s": time.time() - start, "time_part2_s": time.time() - t2,
    }
    with open(path("result.json"), "w") as f:
        json.dump(result, f, indent=2)
    figure(reg, f_id, true_points)
    for k, v in result.items():
        print(f"{k}: {v}")


def figure(reg, forces, true_points):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    tets = reg.cells_dict["tetra"]
    faces = np.vstack([tets[:, [1, 2, 3]], tets[:, [0, 3, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 1]]])
    _, index, counts = np.unique(np.sort(faces, axis=1), axis=0, return_index=True, return_counts=True)
    faces = faces[index[counts == 1]]
    x = reg.points
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(111, projection="3d")
    ax.view_init(elev=20, azim=-60)
    ax.add_collection3d(Poly3DCollection(x[faces], facecolor=(0.8, 0.55, 0.5, 0.25), edgecolor=(0.5, 0.3, 0.3, 0.08), linewidths=0.2))
    norms = np.linalg.norm(forces, axis=1)
    big = norms >= 0.05 * norms.max()
    scale = 0.15 * np.linalg.norm(x.max(axis=0) - x.min(axis=0)) / norms.max()
    ax.quiver(*x[big].T, *(scale * forces[big]).T, color="tab:green", linewidth=0.8, arrow_length_ratio=0.25)
    ax.scatter(*true_points.T, s=1, color="tab:red", alpha=0.3)
    c, h = (x.max(axis=0) + x.min(axis=0)) / 2, (x.max(axis=0) - x.min(axis=0)).max() / 2
    for axis, v in zip("xyz", c):
        getattr(ax, f"set_{axis}lim")(v - h, v + h)
    ax.set_box_aspect((1, 1, 1))
    ax.set_title("Identified change of boundary forces, supine to flank (green)\n"
                 "true contact and held nodes in either scan (red)", fontsize=10)
    fig.savefig(path("forces.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bcid", default=os.path.join(ROOT, "build", "bcid"))
    parser.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data", "sofa"))
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "liver-supine-to-flank"))
    parser.add_argument("--identification", choices=("exact", "regularised"), default="exact",
                        help="bcid register's identification (default exact)")
    parser.add_argument("--noise-level", type=float, help="the regularised mode's noise level (m); default: estimated")
    parser.add_argument("--noise-selection", choices=("discrepancy", "plateau"),
                        help="bcid register's noise selection for the regularised mode (default discrepancy)")
    parser.add_argument("--hold-unmoved", type=float, help="bcid register's hold_unmoved (m): hold the surface that "
                        "the two scans show unmoved (default: off)")
    ARGS = parser.parse_args()
    main()
