#!/usr/bin/env bash
# The sanitizer step of CI: installs clang-14 if missing, builds build-san/ (clang, ASan + UBSan,
# libFuzzer targets), runs the unit tests under the sanitizers (all but those of
# sanitizer-skip.txt; the CLI tests run in the normal step; see README, Reliability) and each fuzz target for
# a fixed number of executions with a fixed seed (fuzz/ci-runs.txt) from its seed corpus, but
# those of fuzz/open-findings.txt. Any sanitizer report, test failure or fuzz finding fails the step.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-san"

"$root/scripts/install-deps.sh" clang-14 libclang-rt-14-dev

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# -O1: the sanitizers' usual level (fast enough to run, quick to build); line tables for reports.
# Without CGAL: its meshing TU alone took 172 s of this build (its own tests run in the normal step,
# and CGAL reads no file of ours: bcid hands it an image in memory). A unity build (eight sources
# to a unit), and only what this step runs: the unit tests and the fuzz targets (with the modules
# they load), not the tool, the Python package or the report's assets.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 "${launcher[@]}" \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -gline-tables-only -DNDEBUG" -DCMAKE_UNITY_BUILD=ON \
  -DBCID_SANITIZE=ON -DBCID_BUILD_FUZZERS=ON -DBCID_BUILD_TESTS=ON -DBCID_WITH_CGAL=OFF \
  -DBCID_BUILD_PYTHON=OFF >/dev/null
mapfile -t fuzz_targets < <(sed 's/^/fuzz_/' "$build/fuzz/targets.txt")
cmake --build "$build" -j"$(nproc)" --target bcid_tests "${fuzz_targets[@]}"

source "$root/scripts/sanitizer-env.sh"

# bcid_tests in two shards at once, without the tests of sanitizer-skip.txt (the CLI tests run
# in the normal step). One process per shard: leaks are checked at its exit.
filter="-$(grep -v '^#' "$root/scripts/sanitizer-skip.txt" | paste -sd:)"
pids=()
for shard in 0 1; do
  GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$shard "$build/tests/bcid_tests" --gtest_filter="$filter" \
    --gtest_brief=1 >"$build/sanitizer-tests-$shard.log" 2>&1 &
  pids+=($!)
done
failed=0
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
for shard in 0 1; do
  if ((failed)); then tail -80 "$build/sanitizer-tests-$shard.log"; else tail -1 "$build/sanitizer-tests-$shard.log"; fi
done
((failed == 0)) || exit 1

# Each fuzz target from its seed corpus for a fixed number of executions with a fixed seed
# (fuzz/ci-runs.txt, about 20 s each, slowest first), two at once. The same seed and count on
# every run, but not quite the same mutations on every machine (see the finding's note below), so
# a finding prints its input.
mkdir -p "$build/fuzz/artifacts"
fuzz_one() {
  local target=$1 runs=$2 timeout=$3 corpus
  corpus=$(mktemp -d)
  local start=$SECONDS
  if "$build/fuzz/fuzz_$target" "$corpus" "$root/fuzz/corpus/$target" -seed=1 -runs="$runs" \
      -max_len=8192 -rss_limit_mb=2048 -timeout="$timeout" -print_final_stats=1 \
      -artifact_prefix="$build/fuzz/artifacts/$target-" >"$build/fuzz/$target.log" 2>&1; then
    echo "fuzz_$target: $runs runs, $((SECONDS - start)) s, $(grep -o 'stat::peak_rss_mb: *[0-9]*' "$build/fuzz/$target.log")"
  else
    echo "fuzz_$target: FINDING (seed 1, $runs runs)"
    tail -40 "$build/fuzz/$target.log"
    # The input itself (at most -max_len bytes): runs part from one machine to another after a
    # few thousand inputs (libFuzzer's compared values include heap addresses), so the finding
    # may not come back elsewhere; this reproduces it.
    local artifact
    for artifact in "$build/fuzz/artifacts/$target-"*; do
      [[ -f $artifact ]] || continue
      echo "fuzz_$target: input $(basename "$artifact"), base64 (echo ... | base64 -d > input):"
      base64 -w0 "$artifact"
      echo
    done
    rm -rf "$corpus"
    return 1
  fi
  rm -rf "$corpus"
}
# In the order of fuzz/ci-runs.txt (slowest first); a built target without a line there fails.
while read -r target; do
  grep -q "^$target " "$root/fuzz/ci-runs.txt" || { echo "fuzz_$target: no entry in fuzz/ci-runs.txt"; exit 1; }
done <"$build/fuzz/targets.txt"
pids=()
status=0
while read -r target; do
  grep -qx "$target" "$build/fuzz/targets.txt" || continue
  if grep -q "^$target " "$root/fuzz/open-findings.txt"; then
    echo "fuzz_$target: skipped (fuzz/open-findings.txt)"
    continue
  fi
  runs=$(awk -v t="$target" '$1 == t { print $2 }' "$root/fuzz/ci-runs.txt")
  timeout=$(awk -v t="$target" '$1 == t { print ($3 == "" ? 10 : $3) }' "$root/fuzz/ci-runs.txt")
  [[ -n $runs ]] || { echo "fuzz_$target: no entry in fuzz/ci-runs.txt"; exit 1; }
  fuzz_one "$target" "$runs" "$timeout" &
  pids+=($!)
  if ((${#pids[@]} == 2)); then
    wait "${pids[0]}" || status=1
    pids=("${pids[1]}")
  fi
done < <(awk '!/^#/ && NF { print $1 }' "$root/fuzz/ci-runs.txt")
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
