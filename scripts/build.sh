#!/usr/bin/env bash
# Configures the Release tree in build/ (tests and benchmarks enabled) and builds it, after
# scripts/setup.sh: everything, or only the targets named (scripts/demo.sh builds `shellsound`).
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_NOHASHDIR=1
# Paths relative to the checkout, so that clones at other paths share ccache's results.
export CCACHE_BASEDIR="$PWD"
[ -f build/CMakeCache.txt ] || cmake --preset release >/dev/null
if (($#)); then
  cmake --build build -j"$(nproc)" --target "$@"
else
  cmake --build build -j"$(nproc)"
fi
