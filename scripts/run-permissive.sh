#!/usr/bin/env bash
# The permissive build's CI step: bcid without its GPL back-ends (-DBCID_WITH_CHOLMOD=OFF
# -DBCID_WITH_GMSH=OFF: Eigen's SimplicialLDLT, no .msh), built into build-permissive/; the
# command-line suites run on it (they drive the whole pipeline: simulate, register, evaluate,
# bad inputs, output folders), then it is checked as a package (scripts/check-package.sh): its
# --version must say BSD-3-Clause.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-permissive"
"$root/scripts/install-deps.sh"
launcher=()
command -v ccache >/dev/null && [[ -z ${CCACHE_DISABLE:-} ]] && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# A unity build (the sources compiled eight to a unit: about a third less compile time); the main
# build compiles each file alone, which keeps every file's own includes checked.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" -DCMAKE_UNITY_BUILD=ON \
  -DBCID_WITH_CHOLMOD=OFF -DBCID_WITH_GMSH=OFF -DBCID_WITH_CGAL=OFF -DBCID_BUILD_TESTS=ON -DBCID_BUILD_PYTHON=OFF \
  -DBCID_WARNINGS_AS_ERRORS=ON >/dev/null
cmake --build "$build" -j"$(nproc)" --target bcid_cli bcid_run bcid_report_assets
"$build/bcid" --version | grep -q "^licence of this build: BSD-3-Clause" ||
  { "$build/bcid" --version; echo "run-permissive: the permissive build does not say BSD-3-Clause" >&2; exit 1; }
(cd "$build" && ctest --output-on-failure -j"$(nproc)" -R '^cli\.')
"$root/scripts/check-package.sh" "$build"
