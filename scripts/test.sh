#!/usr/bin/env bash
# Set-up, build, and the test suite (CTest + GoogleTest): every test, or with --fast only those
# labelled `fast` (each under 10 s). Other arguments go to ctest (e.g. -R Scene).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
args=()
for a in "$@"; do
  if [ "$a" = "--fast" ]; then args+=(-L fast); else args+=("$a"); fi
done
cd build && ctest --output-on-failure -j"$(nproc)" "${args[@]}"
