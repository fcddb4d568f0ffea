#!/usr/bin/env bash
# Frequency bands (acoustics/transfer.h, TransferBand): the default can's modes 40-44
# (1574.0-1585.4 Hz, one band of 5 % width) transferred on the standard preset with one mesh and
# one factorization per frequency (--band-width 0, the baseline) and then as one band (one mesh,
# one factorization at 1575.1 Hz, GMRES for the other four), one after the other in this script.
# Prints each run's wall time, peak memory and per-mode log lines, the ratio, and the largest
# relative difference of the radiation dampings.
#
#   cmake --build build -j2 --target shellsound
#   bash scripts/demo.sh                       # writes out/demo/can.modes.h5 (50 modes)
#   benchmarks/transfer_bands.sh [BUILD_DIR=build] [MODES=out/demo/can.modes.h5] [WORK_DIR=a new temporary one]
#
# About 18 minutes on 2 cores (the baseline 14 of them); 12 GB peak.
set -euo pipefail
build=${1:-build}
modes=${2:-out/demo/can.modes.h5}
work=${3:-$(mktemp -d)}
shellsound=$build/cli/shellsound
[[ -x $shellsound ]] || { echo "transfer_bands: $shellsound is missing; build it: cmake --build $build -j2 --target shellsound" >&2; exit 1; }
[[ -f $modes ]] || { echo "transfer_bands: $modes is missing; make it: bash scripts/demo.sh" >&2; exit 1; }
mkdir -p "$work"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A wall
for variant in "per-frequency --band-width 0" "band"; do
  set -- $variant
  name=$1
  shift
  rm -rf "$work/$name.ffat.h5" "$work/$name.ffat.h5.partial"
  /usr/bin/time -f "%e %M" -o "$work/$name.time" "$shellsound" transfer "$modes" -o "$work/$name.ffat.h5" \
    --modes 40 41 42 43 44 "$@" > "$work/$name.log" 2>&1
  read -r seconds kb < "$work/$name.time"
  wall[$name]=$seconds
  echo "$name: ${seconds} s wall, $((kb / 1024)) MiB peak, load after $(cut -d' ' -f1-3 /proc/loadavg)"
  grep -o '\] mode [0-9]* (.*' "$work/$name.log" | cut -c3-
done
python3 - "$work" "${wall[per-frequency]}" "${wall[band]}" <<'EOF'
import re, sys
work, base, band = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
def dampings(name):
    d = {}
    for line in open(f"{work}/{name}.log"):
        m = re.search(r"\] mode (\d+) \(.*d_rad ([0-9.e+-]+) 1/s", line)
        if m: d[int(m.group(1))] = float(m.group(2))
    return d
a, b = dampings("per-frequency"), dampings("band")
worst = max(abs(b[i] / a[i] - 1) for i in a)
print(f"band / per-frequency: {base / band:.2f}x faster; radiation dampings equal to {worst:.1e} (relative, "
      f"as logged to 4 digits)")
EOF
