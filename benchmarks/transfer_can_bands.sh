#!/usr/bin/env bash
# The default can's bands at the first, middle and top of its range to 5 kHz, transferred by an
# engine of before (a shellsound binary built from an earlier commit) and by this one, one after
# the other in this script, each band as `transfer --modes <the band's modes>` (standard preset):
# each band's wall time with both, and the ratio. The bands: 1480-1482 Hz (modes 36-39, the first
# on the modal mesh's 20k triangles), 2967-3001 Hz (the middle) and 4899-4990 Hz (the top, 10
# modes). With the engine of today, a band is solved on the air mesh it shares with its
# neighbours (docs/theory.md §11.1), so its time includes that mesh.
#
#   git worktree add ../before 67e2454 && (cd ../before && bash scripts/build.sh shellsound)
#   shellsound modes out/demo/can.obj --thickness 0.0005 --fmax 5000 -o can217.modes.h5
#   benchmarks/transfer_can_bands.sh ../before/build/shellsound build/cli/shellsound can217.modes.h5 [WORK_DIR]
#
# (The engine of 67e2454 kept its binary in build/shellsound.) About 45 minutes on 2 cores; 17 GB
# peak at the top band.
set -euo pipefail
before=$1
after=$2
modes=$3
work=${4:-$(mktemp -d)}
for b in "$before" "$after"; do
  [[ -x $b ]] || { echo "transfer_can_bands: $b is not an executable shellsound" >&2; exit 1; }
done
[[ -f $modes ]] || { echo "transfer_can_bands: $modes is missing; make it as the header says" >&2; exit 1; }
mkdir -p "$work"
# The bands' modes, from the model's frequencies (the 5 % bands of the standard preset).
read -r -a band_modes < <(/usr/bin/python3 - "$modes" <<'EOF'
import sys, h5py, numpy as np
f = np.sqrt(h5py.File(sys.argv[1], "r")["modes/eigenvalues"][()]) / (2 * np.pi)
bands = []
for i, x in enumerate(f):
    if not bands or x > 1.05 * f[bands[-1][0]]:
        bands.append([])
    bands[-1].append(i)
high = [b for b in bands if f[b[0]] >= 1480]
picked = [high[0], high[len(high) // 2], high[-1]]
print(" ".join(",".join(map(str, b)) for b in picked))
EOF
)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%-22s %12s %12s %8s\n" "band (modes)" "before (s)" "after (s)" "ratio"
for band in "${band_modes[@]}"; do
  list=${band//,/ }
  declare -A wall=()
  for engine in before after; do
    binary=$before
    [[ $engine == after ]] && binary=$after
    out=$work/$engine.${band%%,*}.ffat.h5
    rm -rf "$out" "$out.partial"
    /usr/bin/time -f "%e" -o "$work/$engine.time" "$binary" transfer "$modes" -o "$out" --modes $list \
      > "$work/$engine.${band%%,*}.log" 2>&1
    wall[$engine]=$(cat "$work/$engine.time")
  done
  printf "%-22s %12s %12s %8s\n" "${band%%,*}-${band##*,} ($(wc -w <<<"$list"))" "${wall[before]}" "${wall[after]}" \
    "$(/usr/bin/python3 -c "print(f'{${wall[before]} / ${wall[after]}:.2f}x')")"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
