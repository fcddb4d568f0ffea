#!/usr/bin/env bash
# Pulsating sphere, ka = 5, to 1 % error at 3a (issue 3, "Performance"): the whole
# `shellsound transfer` command with the project's default (shells path, preset standard: FEM to
# 1.31a, PML to 1.81a, + outgoing multipole expansion to the sample shells, graded layers, ZMUMPS, OpenBLAS)
# against the naive path in the same run: deal.II Q2 hexes in uniform radial layers (no grading),
# the same PML (Bermúdez, 0.5a, 8 layers, here equally spaced), the FEM domain filled out to the
# outermost sample shell (6a, every shell sampled from the FEM solution), UMFPACK on the reference
# BLAS, refined (points per wavelength) until the error at 3a is ≤ 1 %. Floor: ≥ 10× faster.
#
#   cmake --build build -j2 --target shellsound bench_transfer_vs_naive
#   benchmarks/transfer_vs_naive.sh [BUILD_DIR=build] [PPW steps, default "8 10 12 14 16 20 24"]
#
# Both paths see the same angular resolution (the Neumann data's degree decides it: 4 cells per
# cube edge for this n = 0 field), so the naive baseline here is favourable to the naive path.
# The error is max over 400 random directions |p_FFAT − p_exact| / max |p_exact| at R = 3a.
set -euo pipefail
build=${1:-build}
steps=${2:-"8 10 12 14 16 20 24"}
shellsound=$build/cli/shellsound
bench=$build/benchmarks/bench_transfer_vs_naive
for exe in "$shellsound" "$bench"; do
  [[ -x $exe ]] || { echo "transfer_vs_naive: $exe is missing; build it: cmake --build $build -j2 --target shellsound bench_transfer_vs_naive" >&2; exit 1; }
done
# The reference BLAS (and LAPACK, so that OpenBLAS's LAPACK does not pull libopenblas in) of
# Debian's alternatives, put first on the library path of the naive command only.
ref_blas=/usr/lib/x86_64-linux-gnu/blas ref_lapack=/usr/lib/x86_64-linux-gnu/lapack
[[ -e $ref_blas/libblas.so.3 ]] || { echo "transfer_vs_naive: no reference BLAS in $ref_blas; install it: apt-get install libblas3" >&2; exit 1; }
[[ -e $ref_lapack/liblapack.so.3 ]] || { echo "transfer_vs_naive: no reference LAPACK in $ref_lapack; install it: apt-get install liblapack3" >&2; exit 1; }
naive_env=(env LD_LIBRARY_PATH="$ref_blas:$ref_lapack${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
libs=$("${naive_env[@]}" ldd "$bench")
if ! grep -q "libblas.so.3 => $ref_blas/libblas.so.3" <<<"$libs" || grep -q libopenblas <<<"$libs"; then
  echo "transfer_vs_naive: the naive command would not run on the reference BLAS:" >&2
  grep -E "blas|lapack" <<<"$libs" >&2
  exit 1
fi
[[ $(id -u) -eq 0 ]] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

dir=$(mktemp -d /tmp/transfer_vs_naive.XXXXXX)
trap 'rm -rf "$dir"' EXIT
ka=5
"$bench" model "$dir/sphere.modes.h5" $ka

# "wall cpu" seconds of one whole command (cpu = user + sys: less sensitive to the other users of
# a shared machine); its output is kept in $dir/log.
timed() {
  /usr/bin/time -f "%e %U %S" -o "$dir/time" "$@" >>"$dir/log" 2>&1 ||
    { echo "transfer_vs_naive: failed: $*" >&2; tail -20 "$dir/log" >&2; exit 1; }
  awk '{ print $1, $2 + $3 }' "$dir/time"
}
# awk's exit status: 0 when the comparison holds (bc does not read 3.1e-02).
holds() { awk "BEGIN { exit !($1) }"; }

echo "pulsating sphere a = 0.1 m, ka = $ka, 5120-triangle modal model; load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "naive: Q2 uniform layers, FEM to 6a + PML, UMFPACK, reference BLAS ($ref_blas/libblas.so.3)"
printf "%6s %10s %10s %10s %12s\n" ppw unknowns "wall (s)" "cpu (s)" "error at 3a"
naive_wall="" naive_cpu=""
for ppw in $steps; do
  out=$dir/naive_$ppw.ffat.h5
  read -r wall cpu < <(timed "${naive_env[@]}" "$bench" naive "$dir/sphere.modes.h5" "$out" "$ppw")
  read -r unknowns err _ < <("$bench" error "$out" $ka)
  printf "%6s %10s %10.2f %10.2f %12.3e\n" "$ppw" "$unknowns" "$wall" "$cpu" "$err"
  if holds "$err <= 0.01"; then naive_wall=$wall naive_cpu=$cpu; break; fi
done

# The default: the plain command, three times (it takes seconds), the median wall and cpu.
walls=() cpus=()
for run in 1 2 3; do
  rm -f "$dir/default.ffat.h5"
  read -r wall cpu < <(timed "$shellsound" transfer "$dir/sphere.modes.h5" -o "$dir/default.ffat.h5")
  walls+=("$wall") cpus+=("$cpu")
done
median() { printf "%s\n" "$@" | sort -g | sed -n 2p; }
wall=$(median "${walls[@]}") cpu=$(median "${cpus[@]}")
read -r unknowns err _ < <("$bench" error "$dir/default.ffat.h5" $ka)
printf "default (standard, shells, ZMUMPS, OpenBLAS): %s unknowns, wall %.2f s (runs: %s), cpu %.2f s, error at 3a %.3e\n" \
  "$unknowns" "$wall" "${walls[*]}" "$cpu" "$err"
holds "$err <= 0.01" || echo "default misses 1 % at 3a"
if [[ -z $naive_wall ]]; then
  echo "naive did not reach 1 % at 3a within ppw steps: $steps"
  exit 1
fi
ratio=$(awk -v a="$naive_wall" -v b="$wall" 'BEGIN { print a / b }')
ratio_cpu=$(awk -v a="$naive_cpu" -v b="$cpu" 'BEGIN { print a / b }')
printf "ratio naive / default: wall %.1fx (floor 10x: %s), cpu %.1fx; load after: %s\n" "$ratio" \
  "$(holds "$ratio >= 10" && echo met || echo MISSED)" "$ratio_cpu" "$(cut -d' ' -f1-3 /proc/loadavg)"
