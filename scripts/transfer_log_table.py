#!/usr/bin/env python3
# The per-mode table of a `shellsound transfer` run, from its log (info level): frequency,
# unknowns, how it was solved (its own factorization, or GMRES iterations on its band's), time,
# FFAT terms, grid, fit residual, radiation damping, where the map starts (in units of the
# bounding radius a), its size (complex doubles, KiB) and the memory of the factorization its
# solve used (GB; logs before 2026-12-15 do not have it: "–"). Markdown to stdout,
# totals to stderr.   python3 scripts/transfer_log_table.py transfer.log > table.md
import re, sys
lines = open(sys.argv[1]).read().splitlines()
start = None
rows = []
total_t = 0; total_kb = 0
for l in lines:
    m = re.search(r"map starts at ([0-9.e+-]+) m \(([0-9.]+) a\)", l)
    if m: start = m.group(2); continue
    m = re.search(r"\] mode (\d+) \(([0-9.]+) Hz, \w+ path([^)]*)\): (\d+) unknowns, ([0-9.]+) s, M = (\d+), grid (\d+)x(\d+), fit residual ([0-9.e+-]+), d_rad ([0-9.e+-]+) 1/s(?:, factors ([0-9.]+) GB)?", l)
    if m:
        i, f, how, u, t, M, a, b, r, d, gb = m.groups()
        g = re.search(r"(\d+) GMRES iterations", how)
        solve = f"GMRES {g.group(1)}" if g else "factorized"
        kb = int(M) * int(a) * int(b) * 16 / 1024
        total_t += float(t); total_kb += kb
        rows.append(f"| {i} | {float(f):.1f} | {int(u):,} | {solve} | {float(t):.1f} | {M} | {a}×{b} | {float(r):.1e} | {float(d):.3g} | {start or '1.25'} | {kb:.0f} | {gb or '–'} |")
        start = None
print("| mode | f (Hz) | unknowns | solve | time (s) | M | grid | fit residual | d_rad (1/s) | map from (a) | map (KB) | factors (GB) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
print("\n".join(rows))
print(f"\n{len(rows)} modes, {total_t:.0f} s of solves, {total_kb/1024:.1f} MiB of maps", file=sys.stderr)
