#!/usr/bin/env bash
# Configures and builds the Release tree in build/ (after scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_NOHASHDIR=1
[ -f build/CMakeCache.txt ] || cmake --preset release >/dev/null
cmake --build build -j"$(nproc)"
