#!/usr/bin/env bash
# The main job on bundled data: installs dependencies, builds Release, and runs the paper's
# scenario 1 end to end into out/example/:
#   1. truth/       the direct simulation (beam fixed at both ends under gravity),
#   2. registered/  the registration of the rest beam onto the truth's surface alone, and the
#                   boundary conditions identified from its constraint forces,
#   3. evaluation/  the registration scored against the truth (the paper's metrics).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" -DBCID_BUILD_TESTS=OFF
bcid="$root/build/bcid"
out="$root/out/example"
rm -rf "$out"
"$bcid" simulate "$root/examples/beam-fixed-both-ends.json" --out "$out/truth"
"$bcid" register --source "$root/examples/beam.vtu" --target "$out/truth/surface.stl" \
    --young-modulus 5000 --poisson-ratio 0.45 --density 1000 --gravity 0 -9.81 0 \
    --out "$out/registered"
"$bcid" evaluate --truth "$out/truth/deformed.vtu" --registered "$out/registered/registered.vtu" \
    --out "$out/evaluation" --report
echo "== $out/registered/boundary_conditions.json (regions, abridged)"
/usr/bin/python3 - "$out" <<'PY' || cat "$out/registered/boundary_conditions.json"
import json, sys
b = json.load(open(sys.argv[1] + "/registered/boundary_conditions.json"))
for i, r in enumerate(b["regions"]):
    print(f"region {i}: {r['kind']}, {r['nodes']} nodes, area {r['area_m2']:.3e} m^2, centroid "
          f"{[round(c, 5) for c in r['centroid_m']]} m, resultant {[float(f'{f:.4g}') for f in r['resultant_N']]} N, "
          f"mean pressure {r['mean_pressure_Pa']:.4g} Pa")
print(f"resultant of all identified forces {[float(f'{f:.4g}') for f in b['resultant_N']]} N")
PY
echo "== $out/evaluation/summary.json"
cat "$out/evaluation/summary.json"
echo "== $out/evaluation/report.html: the registration and its evaluation, open it in a browser"
