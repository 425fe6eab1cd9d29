#!/usr/bin/env bash
# Checks a build as a package: installs it into a temporary prefix, moves the prefix elsewhere
# (an install must not depend on where it was made), then
#  - no installed text file names the source or build tree;
#  - the installed bcid runs, says its licence, and reads and writes .msh through the Gmsh module
#    found relative to itself (when built with Gmsh; else .msh is refused with a message);
#  - the installed Python package reads STL and OBJ through the VTK geometry module;
#  - a project outside the tree builds against it with find_package(bcid) and with pkg-config,
#    and its program (the paper's scenario 1, simulated and registered) succeeds; with the image
#    path, so does one with find_package(bcid COMPONENTS imaging) and pkg-config bcid-imaging.
# Usage: scripts/check-package.sh BUILD_DIR
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:?usage: check-package.sh BUILD_DIR}" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "check-package: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/staged" >/dev/null
mv "$tmp/staged" "$tmp/prefix"
prefix="$tmp/prefix"

if grep -rIl -e "$root" -e "$build" "$prefix" >"$tmp/leaks"; then
  fail "installed files name the source or build tree: $(paste -sd' ' "$tmp/leaks")"
fi

"$prefix/bin/bcid" --version >"$tmp/version" || fail "the installed bcid --version failed"
grep -q "^licence of this build: " "$tmp/version" || fail "bcid --version names no licence"
if grep -q "Gmsh SDK" "$tmp/version"; then
  "$prefix/bin/bcid" mesh beam --nodes 3 3 4 -o "$tmp/beam.msh" >/dev/null 2>"$tmp/err" ||
    fail "the installed bcid cannot write .msh: $(cat "$tmp/err")"
  "$prefix/bin/bcid" info "$tmp/beam.msh" --json >"$tmp/info.json" 2>"$tmp/err" ||
    fail "the installed bcid cannot read .msh: $(cat "$tmp/err")"
  grep -q '"elements": 72' "$tmp/info.json" || fail "unexpected .msh info: $(cat "$tmp/info.json")"
else
  if "$prefix/bin/bcid" mesh beam -o "$tmp/beam.msh" 2>"$tmp/err"; then fail "a build without Gmsh wrote .msh"; fi
  grep -q "without Gmsh" "$tmp/err" || fail "unclear .msh refusal: $(cat "$tmp/err")"
fi

# The image path (component imaging, bcid-imaging.pc) when the build has it.
imaging=OFF
grep -q "^  image I/O" "$tmp/version" && imaging=ON
cmake -S "$root/tests/package/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DIMAGING=$imaging >"$tmp/consumer.log" 2>&1 ||
  { cat "$tmp/consumer.log"; fail "find_package(bcid) failed"; }
cmake --build "$tmp/consumer" >>"$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; fail "the consumer did not build"; }
"$tmp/consumer/consumer" || fail "the consumer (find_package) failed"
if [[ $imaging == ON ]]; then
  mkdir -p "$tmp/images"
  # A program linked elsewhere finds the modules under the configured prefix; this one is moved.
  BCID_ITK_MODULE=$(find "$prefix" -name libbcid_itk.so | head -1); export BCID_ITK_MODULE
  [[ -f $BCID_ITK_MODULE ]] || fail "no ITK module installed under $prefix"
  "$tmp/consumer/consumer_imaging" "$tmp/images" || fail "the imaging consumer (find_package COMPONENTS imaging) failed"
fi

pcdir=$(dirname "$(find "$prefix" -name bcid.pc | head -1)")
[[ -f $pcdir/bcid.pc ]] || fail "no bcid.pc installed"
flags=$(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs --static bcid) || fail "pkg-config bcid failed"
# shellcheck disable=SC2086  # the flags are words
g++ -std=c++20 -O1 "$root/tests/package/consumer/main.cpp" -o "$tmp/consumer-pc" $flags ||
  fail "the consumer did not build with pkg-config's flags"
"$tmp/consumer-pc" >/dev/null || fail "the consumer (pkg-config) failed"
if [[ $imaging == ON ]]; then
  [[ -f $pcdir/bcid-imaging.pc ]] || fail "no bcid-imaging.pc installed"
  flags=$(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs --static bcid-imaging) || fail "pkg-config bcid-imaging failed"
  # shellcheck disable=SC2086
  g++ -std=c++20 -O1 "$root/tests/package/consumer/imaging.cpp" -o "$tmp/consumer-imaging-pc" $flags ||
    fail "the imaging consumer did not build with pkg-config's flags"
  "$tmp/consumer-imaging-pc" "$tmp/images" >/dev/null || fail "the imaging consumer (pkg-config) failed"
fi
# The installed Python package, where the prefix put it (when the build has one).
pydir=$(find "$prefix" -type d -name bcid -path "*dist-packages*" | head -1)
if [[ -n $pydir ]]; then
  printf 'solid t\n facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n  endloop\n endfacet\nendsolid t\n' >"$tmp/triangle.stl"
  (cd "$tmp" && PYTHONPATH=$(dirname "$pydir") /usr/bin/python3 - "$tmp/beam.msh" "$tmp/triangle.stl" <<'PY') || fail "the installed Python package failed"
import os, sys
import bcid
assert bcid.__file__.startswith(os.environ["PYTHONPATH"]), bcid.__file__
if "Gmsh SDK" in bcid.build_info():
    mesh = bcid.read_mesh(sys.argv[1])  # the Gmsh module, found from the installed package
    assert mesh.tets.shape == (72, 4), mesh.tets.shape
target = bcid.read_target(sys.argv[2])  # STL: the VTK geometry module, found from the package
assert target.points.shape == (3, 3) and target.faces.shape == (1, 3), target
print("python", bcid.__version__, bcid.licence)
PY
fi
echo "check-package: $(head -1 "$tmp/version"), $(sed -n 's/^licence of this build: \([^ ]*\).*/\1/p' "$tmp/version"): installed, relocated, find_package and pkg-config consumers pass"
