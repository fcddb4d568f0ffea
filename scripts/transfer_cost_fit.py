#!/usr/bin/env python3
"""The transfer cost model's fit and its check (acoustics/transfer_cost.cpp;
docs/performance.md, "The transfer cost model").

  python3 scripts/transfer_cost_fit.py fit transfer.log
      fits the model's constants on the debug log of a whole run
      (`shellsound --log-level debug transfer MODES -o OUT > transfer.log 2>&1`) and prints them
      as transfer_cost.cpp spells them, with each mesh's measurements;
  python3 scripts/transfer_cost_fit.py check transfer.log dry_run.txt
      puts `shellsound transfer MODES --dry-run > dry_run.txt` beside the measured run: each
      band's estimated and measured seconds, and the whole run's.

Standard library only (least squares on logarithms by hand)."""
import math
import re
import sys


def parse(log_path):
    """Meshes in the order solved: each a dict with the counts, times and its modes' rows."""
    meshes, mesh, last_unknowns = [], None, 0
    for line in open(log_path, errors="replace"):
        m = re.search(r"acoustic domain mesh: (\d+) object triangles .* ~(\d+) tets expected", line)
        if m:
            mesh = {"triangles": int(m.group(1)), "expected": int(m.group(2)), "factorizations": [], "modes": [],
                    "direct": [], "maps": []}
            meshes.append(mesh)
            continue
        if mesh is None:
            continue
        m = re.search(r"acoustic domain mesh: (\d+) tetrahedra .*, ([0-9.]+) s$", line.strip())
        if m:
            mesh["tets"], mesh["mesh_s"] = int(m.group(1)), float(m.group(2))
            continue
        m = re.search(r"ZMUMPS analysis: (\d+) unknowns, .* ([0-9.]+) s$", line.strip())
        if m:
            mesh["unknowns"], mesh["analysis_s"] = int(m.group(1)), float(m.group(2))
            continue
        m = re.search(r"ZMUMPS factorization: ([0-9.e+]+) flops, (\d+) MB, ([0-9.]+) s", line)
        if m:
            mesh["factorizations"].append((float(m.group(3)), 1e6 * float(m.group(2))))
            continue
        m = re.search(r"transfer: ([0-9.]+) Hz factorized and solved in ([0-9.]+) s", line)
        if m:
            mesh["direct"].append(float(m.group(2)))
            continue
        m = re.search(r"\] mode (\d+) \(([0-9.]+) Hz, [a-z]+ path(, (\d+) GMRES iterations)?.*?: (\d+) unknowns, ([0-9.]+) s", line)
        if m:
            mesh["modes"].append({"mode": int(m.group(1)), "hz": float(m.group(2)),
                                  "iterations": int(m.group(4) or 0), "seconds": float(m.group(6))})
    return [x for x in meshes if x["modes"] and "unknowns" in x]


def fit_power(xs, ys):
    """y = c x^p by least squares on logarithms: (c, p)."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((a - mx) ** 2 for a in lx)
    p = sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else 0.0
    return math.exp(my - p * mx), p


def lstsq(rows, ys):
    """Least squares for a few columns (normal equations, Gaussian elimination)."""
    k = len(rows[0])
    a = [[sum(r[i] * r[j] for r in rows) for j in range(k)] for i in range(k)]
    b = [sum(r[i] * y for r, y in zip(rows, ys)) for i in range(k)]
    for i in range(k):
        piv = a[i][i]
        for j in range(i + 1, k):
            f = a[j][i] / piv
            for l in range(i, k):
                a[j][l] -= f * a[i][l]
            b[j] -= f * b[i]
    x = [0.0] * k
    for i in reversed(range(k)):
        x[i] = (b[i] - sum(a[i][j] * x[j] for j in range(i + 1, k))) / a[i][i]
    return x


def fit(log_path):
    meshes = parse(log_path)
    print(f"{len(meshes)} meshes, {sum(len(m['modes']) for m in meshes)} modes")
    print("triangles expected_tets tets unknowns mesh_s overhead_s factor_s factors_GB gmres_mode_s(median)")
    for m in meshes:
        first = m["modes"][0]["seconds"]
        m["overhead"] = max(first - (m["direct"][0] if m["direct"] else 0), 0.1)
        gm = sorted(x["seconds"] for x in m["modes"] if x["iterations"] > 0)
        m["gmres"] = gm[len(gm) // 2] if gm else None
        f = m["factorizations"]
        print(f"{m['triangles']:9d} {m['expected']:13d} {m['tets']:7d} {m['unknowns']:8d} {m['mesh_s']:6.1f} "
              f"{m['overhead']:10.1f} {f[0][0] if f else 0:8.1f} {f[0][1] / 1e9 if f else 0:10.2f} "
              f"{m['gmres'] if m['gmres'] else float('nan'):8.1f}")
    # Tetrahedra: log T = a + p log E + q log triangles.
    a, p, q = lstsq([[1.0, math.log(m["expected"]), math.log(m["triangles"])] for m in meshes],
                    [math.log(m["tets"]) for m in meshes])
    print(f"constexpr double kTetsLogScale = {a:.5g}, kTetsPower = {p:.5g}, kTetsTrianglePower = {q:.5g};")
    ratio = sum(m["unknowns"] for m in meshes) / sum(m["tets"] for m in meshes)
    print(f"constexpr double kUnknownsPerTet = {ratio:.4g};")
    # A mesh's set-up (meshing, degrees of freedom, analysis, K and M): a T + b T triangles.
    rows = [[m["tets"], m["tets"] * m["triangles"]] for m in meshes]
    a, b = lstsq(rows, [m["overhead"] for m in meshes])
    print(f"constexpr double kMeshSecondsPerTet = {a:.4g}, kMeshSecondsPerTetPerTriangle = {b:.4g};")
    # Factorizations: a mesh's first is slower (its memory is touched for the first time).
    firsts = [m["factorizations"][0][0] / (sum(t for t, _ in m["factorizations"][1:]) / (len(m["factorizations"]) - 1))
              for m in meshes if len(m["factorizations"]) > 1]
    first = sorted(firsts)[len(firsts) // 2]
    print(f"constexpr double kFirstFactorRatio = {first:.4g};")
    fx = [(m["unknowns"], t / (first if k == 0 else 1.0), by) for m in meshes
          for k, (t, by) in enumerate(m["factorizations"])]
    a, b, c = log_quadratic([x[0] / 1e5 for x in fx], [x[1] for x in fx])
    print(f"constexpr double kFactorLogSeconds[3] = {{{a:.5g}, {b:.5g}, {c:.5g}}};")
    c, p = fit_power([x[0] / 1e5 for x in fx], [x[2] for x in fx])
    print(f"constexpr double kFactorBytes = {c:.4g}, kFactorBytesPower = {p:.4g};")
    # GMRES modes: log t = c0 + c1 x + c2 x² + c3 log(f / 1 kHz), x = log(N / 1e5) (more
    # iterations at higher frequencies on the same mesh).
    gx = [(m["unknowns"], x["hz"], x["seconds"]) for m in meshes for x in m["modes"] if x["iterations"] > 0]
    rows = [[1.0, math.log(n / 1e5), math.log(n / 1e5) ** 2, math.log(f / 1e3)] for n, f, _ in gx]
    c0, c1, c2, c3 = lstsq(rows, [math.log(t) for _, _, t in gx])
    print(f"constexpr double kGmresModeLogSeconds[4] = {{{c0:.5g}, {c1:.5g}, {c2:.5g}, {c3:.5g}}};")
    # A factorized frequency beyond its factorization: its solve, check and map.
    dx = []
    for m in meshes:
        for k, (d, (t, _)) in enumerate(zip(m["direct"], m["factorizations"])):
            dx.append((m["unknowns"], max(d - t, 0.0)))
    print(f"constexpr double kDirectModeSecondsPer100k = {sum(x[1] for x in dx) / sum(x[0] / 1e5 for x in dx):.4g};")


def log_quadratic(xs, ys):
    """log y = a + b log x + c (log x)^2 by least squares: (a, b, c)."""
    return lstsq([[1.0, math.log(x), math.log(x) ** 2] for x in xs], [math.log(y) for y in ys])


def stages(log_path):
    t = {"meshing (gmsh)": 0.0, "analysis (METIS, MUMPS)": 0.0, "air K and M": 0.0, "factorizations": 0.0,
         "GMRES: P(k) and right-hand sides": 0.0, "GMRES: iterations": 0.0, "maps": 0.0}
    counts = {"meshes": 0, "factorizations": 0, "GMRES data": 0}
    total = 0.0
    for line in open(log_path, errors="replace"):
        if m := re.search(r"transfer: air mesh ([0-9.]+) s", line):
            t["meshing (gmsh)"] += float(m.group(1)); counts["meshes"] += 1
        elif m := re.search(r"ZMUMPS analysis: .* ([0-9.]+) s$", line.strip()):
            t["analysis (METIS, MUMPS)"] += float(m.group(1))
        elif m := re.search(r"Helmholtz assembly: .*\(([0-9.]+) s\)", line):
            t["air K and M"] += float(m.group(1))
        elif m := re.search(r"ZMUMPS factorization: .* ([0-9.]+) s$", line.strip()):
            t["factorizations"] += float(m.group(1)); counts["factorizations"] += 1
        elif m := re.search(r"(\d+) data at .* assembly ([0-9.]+) s, iterations ([0-9.]+) s", line):
            counts["GMRES data"] += int(m.group(1))
            t["GMRES: P(k) and right-hand sides"] += float(m.group(2)); t["GMRES: iterations"] += float(m.group(3))
        elif m := re.search(r"map in ([0-9.]+) s", line):
            t["maps"] += float(m.group(1))
        if m := re.search(r"\] mode \d+ \(.*: \d+ unknowns, ([0-9.]+) s", line):
            total += float(m.group(1))
    print("| stage | seconds | share |")
    print("|---|---|---|")
    for k, v in t.items():
        print(f"| {k} | {v:.0f} | {v / total:.1%} |")
    rest = total - sum(t.values())
    print(f"| the rest (degrees of freedom, point location, direct solves and checks, sidecar files) | {rest:.0f} | {rest / total:.1%} |")
    print(f"| **all modes** | **{total:.0f}** | |")
    print(", ".join(f"{v} {k}" for k, v in counts.items()))
    print()
    print("| mesh | f (Hz) | surface triangles | tetrahedra | unknowns | factorizations | modes | GMRES iterations | seconds |")
    print("|---|---|---|---|---|---|---|---|---|")
    for i, m in enumerate(parse(log_path)):
        its = [x["iterations"] for x in m["modes"] if x["iterations"] > 0]
        hz = [x["hz"] for x in m["modes"]]
        span = f"{min(its)}–{max(its)}" if its else "–"
        print(f"| {i} | {min(hz):.0f}–{max(hz):.0f} | {m['triangles']:,} | {m['tets']:,} | {m['unknowns']:,} | "
              f"{len(m['factorizations'])} | {len(m['modes'])} | {span} | {sum(x['seconds'] for x in m['modes']):.0f} |")


def check(log_path, dry_path):
    meshes = parse(log_path)
    modes = [x for m in meshes for x in m["modes"]]
    bands = []
    for line in open(dry_path):
        m = re.match(r"\s*(\d+)?\s+(\d+)\s+(\d+)\s+([0-9.]+)-([0-9.]+)\s", line)
        if m and not line.startswith("mesh"):
            bands.append({"mesh": m.group(1), "modes": int(m.group(3)), "lo": float(m.group(4)),
                          "hi": float(m.group(5)), "estimate": float(line.split()[-1] if m.group(1) is None else line.split()[-2])})
        t = re.match(r"total: ([0-9.]+) s", line)
        if t:
            total_estimate = float(t.group(1))
    print("band  f (Hz)            modes  estimated (s)  measured (s)  error")
    worst, measured_total = 0.0, 0.0
    for i, b in enumerate(bands):
        got = [x for x in modes if b["lo"] - 0.06 <= x["hz"] <= b["hi"] + 0.06]
        measured = sum(x["seconds"] for x in got)
        measured_total += measured
        err = b["estimate"] / measured - 1 if measured > 0 else float("nan")
        worst = max(worst, abs(err))
        print(f"{i:4d}  {b['lo']:7.1f}-{b['hi']:<7.1f} {len(got):5d} {b['estimate']:14.0f} {measured:13.1f} {err:+7.1%}")
    print(f"whole run: estimated {total_estimate:.0f} s, measured {measured_total:.0f} s "
          f"({total_estimate / measured_total - 1:+.1%}); worst band {worst:.1%}")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "fit":
        fit(sys.argv[2])
    elif len(sys.argv) == 3 and sys.argv[1] == "stages":
        stages(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "check":
        check(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
