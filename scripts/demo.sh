#!/usr/bin/env bash
# The main job on the built-in default object (DESIGN.md's steel can): set-up, build, run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/synthesis/shellsound demo -o out/demo "$@"
