# %% [markdown]
# # The paper's scenario 1 from Python
#
# A notebook-style script (cells marked `# %%`, as Jupyter, VS Code and Spyder read them):
# the truth by direct simulation, the registration onto its surface alone, the identified
# boundary conditions, and the evaluation against the truth. Run it as it is with
# `/usr/bin/python3 examples/python/scenario_one.py [OUT]` after the README's set-up command.

# %%
import json
import os
import sys

import numpy as np

import bcid

here = os.path.dirname(os.path.abspath(__file__))
examples = os.path.dirname(here)
out = sys.argv[1] if len(sys.argv) > 1 else "out/python-example"
print(bcid.build_info().splitlines()[1])

# %% [markdown]
# ## The truth: the paper's beam held at both ends under gravity
# The scene is the CLI's scene file, as a dict (a path works too).

# %%
with open(os.path.join(examples, "beam-fixed-both-ends.json")) as f:
    scene = json.load(f)
scene["mesh"] = os.path.join(examples, "beam.vtu")
truth = bcid.simulate(scene, out=os.path.join(out, "truth"))
print(f"sag {1000 * truth.summary['max_displacement_m']:.2f} mm, weight {truth.summary['total_weight_N']:.5f} N, "
      f"carried by the fixed nodes: {truth.constraint_force.sum(axis=0)[1]:.5f} N")

# %% [markdown]
# ## Registration onto the deformed surface alone
# Only E, nu, rho and g are known; the target is the surface file a scan would give.

# %%
reg = bcid.register({"material": {"young_modulus": 5000, "poisson_ratio": 0.45, "density": 1000},
                     "gravity": [0, -9.81, 0]},
                    source=os.path.join(examples, "beam.vtu"),
                    target=os.path.join(out, "truth", "surface.stl"),
                    out=os.path.join(out, "registered"))
print(reg)

# %% [markdown]
# ## The identified boundary conditions

# %%
for i, r in enumerate(reg.regions):
    print(f"region {i}: {r['kind']:5} {r['nodes']:3d} nodes, centroid {np.round(r['centroid_m'], 4)} m, "
          f"resultant {np.round(r['resultant_N'], 4)} N")
print("identified resultant", np.round(reg.resultant, 6), "N; weight", truth.summary["total_weight_N"], "N")

# %% [markdown]
# ## Against the truth (the paper's metrics)

# %%
metrics = bcid.evaluate(truth, reg, out=os.path.join(out, "evaluation"))
e = metrics["von_mises_rel_error"]
loc = metrics["forces"]["localisation"]
print(f"von Mises error: mean {100 * e['mean']:.2f} %, median {100 * e['median']:.2f} %, max {100 * e['max']:.1f} %")
print(f"localisation: precision {loc['precision']:.2f}, recall {loc['recall']:.2f}")
summary = {"regions": len(reg.regions), "von_mises_mean": e["mean"], "precision": loc["precision"],
           "recall": loc["recall"], "resultant_y_N": float(reg.resultant[1]),
           "weight_N": truth.summary["total_weight_N"]}
with open(os.path.join(out, "example.json"), "w") as f:
    json.dump(summary, f, indent=2)
