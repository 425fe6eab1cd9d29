#!/usr/bin/env bash
# Installs dependencies, builds Release with tests, benchmarks and warnings as errors, runs
# every test through CTest, then checks the build as a package (install, relocate, consumers:
# scripts/check-package.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" -DBCID_BUILD_TESTS=ON -DBCID_BUILD_BENCHMARKS=ON -DBCID_WARNINGS_AS_ERRORS=ON
cd "$root/build"
ctest --output-on-failure -j"$(nproc)" "$@"
"$root/scripts/check-package.sh" "$root/build"
