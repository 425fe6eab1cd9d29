# %% [markdown]
# # How the identified forces scale with the stiffness: a sweep over E with Dask
#
# A patient's stiffness is never known. The same target (the paper's beam sagging under
# gravity, made at E = 5 kPa) is registered with E over a decade, 2 to 20 kPa, each case a Dask
# task (a local cluster by default; pass a scheduler address to run the same code on a
# cluster). The weight is carried whatever E is; the pull of the ends that keeps the sagging
# beam stretched grows with E (measured: as E^0.76 over the decade, an elastic part in proportion
# to E on top of one the weight sets): one configuration cannot tell E, which is why the paper
# names several configurations as the way to absolute loads.
#
#     /usr/bin/python3 examples/python/sweep_young_modulus.py [OUT] [SCHEDULER]

# %%
import json
import os
import sys

import numpy as np

import bcid

here = os.path.dirname(os.path.abspath(__file__))
examples = os.path.dirname(here)
source = os.path.join(examples, "beam.vtu")

# %%
def identify(case):
    """Registers the target with Young's modulus E; the forces at each end (z < 3 mm, z > 57 mm)."""
    E, target = case
    reg = bcid.register({"material": {"young_modulus": E, "poisson_ratio": 0.45, "density": 1000},
                         "gravity": [0, -9.81, 0]}, source=source, target=target)
    z = reg.source.points[:, 2]
    near = reg.constraint_force[z < 0.003].sum(axis=0)
    far = reg.constraint_force[z > 0.057].sum(axis=0)
    return {"E": E, "near_end_N": near.tolist(), "far_end_N": far.tolist(),
            "resultant_N": reg.resultant.tolist(), "regions": len(reg.regions)}


# %% [markdown]
# Dask's local cluster starts worker processes that import this file again: what runs the
# sweep stays under the `__main__` guard.

# %%
def main(out, scheduler=None):
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(examples, "beam-fixed-both-ends.json")) as f:
        scene = json.load(f)
    scene["mesh"] = source
    truth = bcid.simulate(scene, out=os.path.join(out, "truth"))
    target = os.path.join(out, "truth", "surface.stl")

    moduli = [float(e) for e in np.geomspace(2000.0, 20000.0, 6)]
    client = None
    if scheduler:
        from dask.distributed import Client
        client = Client(scheduler)
    results = bcid.batch(identify, [(E, target) for E in moduli], client=client)
    failed = [r for r in results if isinstance(r, Exception)]
    if failed:
        sys.exit(f"{len(failed)} cases failed: {failed[0]}")

    E = np.array([r["E"] for r in results])
    pull = np.array([abs(r["near_end_N"][2]) for r in results])
    weight = np.array([r["resultant_N"][1] for r in results])
    slope = np.polyfit(np.log(E), np.log(pull), 1)[0]
    print(f"{'E (Pa)':>9} {'axial pull (N)':>15} {'resultant y (N)':>16}")
    for e, p, w in zip(E, pull, weight):
        print(f"{e:9.0f} {p:15.5f} {w:16.5f}")
    print(f"pull ~ E^{slope:.3f}; the resultant stays the weight ({truth.summary['total_weight_N']:.5f} N)")
    with open(os.path.join(out, "sweep.json"), "w") as f:
        json.dump({"results": results, "pull_exponent": slope,
                   "weight_N": truth.summary["total_weight_N"]}, f, indent=2)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(E, pull, "o-", label="axial pull of one end (|f_z|)")
    ax.loglog(E, weight, "s-", label="vertical resultant (the weight)")
    ax.axvline(5000, color="grey", ls=":", label="E of the truth")
    ax.set_xlabel("Young's modulus E (Pa)")
    ax.set_ylabel("identified force (N)")
    ax.set_title("Identified boundary forces against the assumed stiffness")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sweep.png"), dpi=120)
    print("wrote", os.path.join(out, "sweep.png"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/sweep", sys.argv[2] if len(sys.argv) > 2 else None)
