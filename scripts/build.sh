#!/usr/bin/env bash
# Configures and builds bcid (Release) into build/ with the given extra CMake arguments.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$root/build" -j"$(nproc)"
# The Python package of this build importable by Debian's /usr/bin/python3 (a .pth file in its
# site directory naming build/python), so that `import bcid` works after the set-up command.
if [[ -d "$root/build/python/bcid" ]]; then
  site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
  mkdir -p "$site"
  echo "$root/build/python" >"$site/bcid-build.pth"
fi
