#!/usr/bin/env bash
# Installs bcid's build and test dependencies from Debian 12 packages (idempotent: only the
# missing ones are installed, and the package lists are refreshed only then). Run as root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build git
  libeigen3-dev            # linear algebra (MPL2)
  libsuitesparse-dev liblapack-dev  # CHOLMOD sparse Cholesky (BCID_WITH_CHOLMOD; GPL supernodal module), LAPACK
  libopenblas0-serial      # optimised single-threaded BLAS for CHOLMOD's supernodal factorisation
  libtbb-dev               # threads for batch queries
  libnanoflann-dev         # header-only k-d tree: nearest neighbours of point-cloud targets (BSD)
  libfmt-dev libspdlog-dev # formatting and logging
  nlohmann-json3-dev libcli11-dev  # configuration files and command line
  libvtk9-dev              # .vtu/.vtk/.vtp/.stl/.obj/.ply I/O (BSD)
  libgmsh-dev              # .msh I/O (BCID_WITH_GMSH; GPL)
  libgtest-dev libbenchmark-dev    # tests and benchmarks
  python3-numpy python3-meshio python3-vtk9  # checking outputs as a client would (/usr/bin/python3)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
