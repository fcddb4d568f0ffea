#!/usr/bin/env bash
# The main job on the built-in default object (the steel can, docs/theory.md §0) and the default
# scene: set-up, a build of the `shellsound` target alone (in the same tree as the tests, so that
# scripts/test.sh afterwards builds and runs them), the run, and the wall time of it all.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
bash scripts/setup.sh
bash scripts/build.sh shellsound
./build/cli/shellsound demo -o out/demo "$@"
echo "scripts/demo.sh: $(($(date +%s) - start)) s wall time (set-up, build and the main job)"
