#!/usr/bin/env bash
# Installs bcid's build and test dependencies from Debian 12 packages (idempotent: only the
# missing ones are installed, and the package lists are refreshed only then). Run as root.
# Extra package names given as arguments are installed the same way (the sanitizer step's clang).
set -euo pipefail

packages=(
  build-essential cmake ninja-build git pkg-config
  libeigen3-dev            # linear algebra (MPL2)
  libsuitesparse-dev liblapack-dev  # CHOLMOD sparse Cholesky (BCID_WITH_CHOLMOD; GPL supernodal module), LAPACK
  libopenblas0-pthread     # optimised BLAS for CHOLMOD's supernodal factorisation: its pthreads build can be
                           # called from several threads at once (bcid's parallel BLAS-3 calls; its own threads kept at one)
  libtbb-dev               # threads for batch queries
  libnanoflann-dev         # header-only k-d tree: nearest neighbours of point-cloud targets (BSD)
  libfmt-dev libspdlog-dev # formatting and logging
  nlohmann-json3-dev libcli11-dev  # configuration files and command line
  libvtk9-dev              # .vtu/.vtk/.vtp/.stl/.obj/.ply I/O (BSD)
  zlib1g-dev               # checking compressed VTK XML blocks before VTK reads them (zlib licence)
  libgmsh-dev              # .msh I/O (BCID_WITH_GMSH; GPL)
  libinsighttoolkit5-dev   # the image path: NIfTI, NRRD, MetaImage I/O (BCID_WITH_IMAGING; ITK, Apache-2.0)
  libcgal-dev              # tetrahedral meshes of label images and surfaces (BCID_WITH_CGAL; Mesh_3 GPL-3.0+)
  libgtest-dev libbenchmark-dev    # tests and benchmarks
  python3-numpy python3-meshio python3-vtk9  # checking outputs as a client would (/usr/bin/python3)
  pybind11-dev python3-dev                    # the Python package (BSD, PSF)
  python3-pytest python3-distributed python3-matplotlib  # its tests, Dask batches, the examples' plots
  chromium                 # the report's browser test (headless)
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm fetches the report's libraries at build time: Debian's nodejs and npm unless a Node.js
# (with its npm) is there already, whichever package brought it.
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
