#!/usr/bin/env bash
# The main job on bundled data: installs dependencies, builds Release, and runs the paper's
# scenario 1 (beam fixed at both ends under gravity) into out/beam-fixed-both-ends/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" -DBCID_BUILD_TESTS=OFF
"$root/build/bcid" simulate "$root/examples/beam-fixed-both-ends.json" --out "$root/out/beam-fixed-both-ends"
cat "$root/out/beam-fixed-both-ends/summary.json"
