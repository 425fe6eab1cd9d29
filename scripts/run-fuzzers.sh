#!/usr/bin/env bash
# Long fuzz runs: each target of build-san/ (built by run-sanitizers.sh) for RUNS executions
# (default 1000000) from its seed corpus, one after the other; logs and any finding go to
# build-san/fuzz/long/; BCID_FUZZ_MAX_SECONDS caps each run's time (0: no cap).
# Usage: scripts/run-fuzzers.sh [RUNS] [TARGET...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-san"
runs=${1:-1000000}
shift || true
targets=("$@")
((${#targets[@]})) || mapfile -t targets <"$build/fuzz/targets.txt"
source "$root/scripts/sanitizer-env.sh"
out="$build/fuzz/long"
mkdir -p "$out"
status=0
for target in "${targets[@]}"; do
  corpus="$out/$target.corpus"
  mkdir -p "$corpus"
  start=$(date +%s)
  if "$build/fuzz/fuzz_$target" "$corpus" "$root/fuzz/corpus/$target" -runs="$runs" \
      -max_total_time="${BCID_FUZZ_MAX_SECONDS:-0}" \
      -max_len=4096 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
      -artifact_prefix="$out/$target-" 2>"$out/$target.log"; then
    result=ok
  else
    result=FINDING
    status=1
  fi
  # The last count is the fuzzing process's own (mesh_msh's Gmsh child prints its stats too).
  executions=$(grep -o "stat::number_of_executed_units: *[0-9]*" "$out/$target.log" | tail -1 | grep -o "[0-9]*$" || echo 0)
  echo "$target: $result, $executions executions in $(($(date +%s) - start)) s"
done
exit $status
