#!/usr/bin/env bash
# Which local optimum each solver reaches on random courses (`generate --seed S`, S = 1…RUNS,
# 1-10 obstacles): one open-loop solve per course and solver from the A* guess at 1e-8 and one at
# the default tolerances, pinned to one core. Prints per solver how often its 1e-8 objective is
# IPOPT's (within 1e-4 relative), lower or higher, and the lowest of all the solvers'; the gap of
# its default-tolerance objective to its own 1e-8 one (median, 90th percentile, max, how many above
# 2 %) by the size of the optimum; time and iterations; and the courses where the solvers differ.
# Run: bench/bench_optima.sh [path/to/quadnav] [RUNS]   (RUNS 100 by default: ~7 minutes)
# SOLVERS="ipopt riccati sqp" selects the solvers (IPOPT, the reference, among them).
set -euo pipefail
Q=$(realpath "${1:-build/quadnav}")
runs=${2:-100}
solvers=${SOLVERS:-ipopt riccati sqp}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# shellcheck source=tight_options.sh
source "$(cd "$(dirname "$0")" && pwd)/tight_options.sh"
for s in $(seq 1 "$runs"); do
  "$Q" generate --seed "$s" --out "$tmp/c.json" >/dev/null 2>&1 || continue  # no A* path: skipped
  for sv in $solvers; do
    for tol in default 1e-8; do
      opts=""
      [ "$tol" = 1e-8 ] && opts="$(tight "--$sv") --max-iter 1000"
      rm -rf "$tmp/s"
      # shellcheck disable=SC2086
      taskset -c 1 "$Q" solve "$tmp/c.json" --solver "$sv" $opts --out "$tmp/s" >/dev/null 2>&1 || true
      python3 - "$tmp/s/summary.json" "$s" "$sv" "$tol" >> "$tmp/rows" <<'PY'
import json, sys
try:
    d = json.load(open(sys.argv[1]))
    print(*sys.argv[2:], d["status"], repr(d["objective"]), d["iterations"], d["solve_time_s"])
except (OSError, ValueError, KeyError):
    print(*sys.argv[2:], "no-output", "nan", 0, 0.0)
PY
    done
  done
done
python3 - "$tmp/rows" "$solvers" <<'PY'
import math, statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
solvers = sys.argv[2].split()
res = {}  # (seed, solver, tol) -> (status, objective, iterations, time)
for s, sv, tol, st, obj, it, t in rows:
    res[int(s), sv, tol] = (st, float(obj), int(it), float(t))
seeds = sorted({k[0] for k in res})
ok = lambda r: r[0] in ("success", "acceptable") and math.isfinite(r[1])
rel = lambda a, b: (a - b) / abs(b)
q90 = lambda v: sorted(v)[math.ceil(0.9 * len(v)) - 1]  # nearest rank
print(f"{len(seeds)} random courses (generate --seed {seeds[0]}-{seeds[-1]}); at 1e-8:")
print(f"{'solver':<8} {'solved':>6} {'=IPOPT':>6} {'lower':>5} {'higher':>6} {'lowest':>6}"
      f" {'time_s med':>10} {'total':>7} {'iter med':>8}")
differ = []
for s in seeds:
    objs = {sv: res[s, sv, "1e-8"][1] for sv in solvers if ok(res[s, sv, "1e-8"])}
    if objs and any(abs(rel(o, min(objs.values()))) > 1e-4 for o in objs.values()):
        differ.append(s)
for sv in solvers:
    tight = [res[s, sv, "1e-8"] for s in seeds]
    solved = sum(ok(r) for r in tight)
    same = lower = higher = lowest = 0
    for s in seeds:
        r, ip = res[s, sv, "1e-8"], res.get((s, "ipopt", "1e-8"))
        objs = [res[s, v, "1e-8"][1] for v in solvers if ok(res[s, v, "1e-8"])]
        if not ok(r):
            continue
        if rel(r[1], min(objs)) <= 1e-4:
            lowest += 1
        if ip is not None and ok(ip):
            d = rel(r[1], ip[1])
            same += abs(d) <= 1e-4
            lower += d < -1e-4
            higher += d > 1e-4
    times = [r[3] for r in tight]
    if "ipopt" not in solvers or sv == "ipopt":  # no reference to compare with
        same = lower = higher = "-"
    print(f"{sv:<8} {solved:>6} {same:>6} {lower:>5} {higher:>6} {lowest:>6}"
          f" {statistics.median(times):>10.3f} {sum(times):>7.2f}"
          f" {statistics.median(r[2] for r in tight):>8.0f}")
print("\nthe default tolerances: gap of the objective to the solver's own 1e-8 objective, by its size")
bands = [(0, 0.05), (0.05, 0.2), (0.2, 1), (1, math.inf)]
print(f"{'solver':<8} {'optimum':<11} {'courses':>7} {'median %':>8} {'p90 %':>7} {'max %':>7}"
      f" {'>2 %':>5} {'max abs':>8}")
for sv in solvers:
    for lo, hi in bands + [(0, math.inf)]:
        gaps = [(rel(res[s, sv, "default"][1], res[s, sv, "1e-8"][1]) * 100,
                 res[s, sv, "default"][1] - res[s, sv, "1e-8"][1]) for s in seeds
                if ok(res[s, sv, "default"]) and ok(res[s, sv, "1e-8"])
                and lo <= res[s, sv, "1e-8"][1] < hi]
        if not gaps:
            continue
        g = [x[0] for x in gaps]
        band = "all" if (lo, hi) == (0, math.inf) else f"{lo}-{hi:g}"
        print(f"{sv:<8} {band:<11} {len(g):>7} {statistics.median(g):>8.2f} {q90(g):>7.2f}"
              f" {max(g):>7.2f} {sum(x > 2 for x in g):>5} {max(x[1] for x in gaps):>8.4f}")
    times = [res[s, sv, "default"][3] for s in seeds]
    print(f"{sv:<8} default tolerances: time median {statistics.median(times):.3f} s,"
          f" total {sum(times):.2f} s, iterations median"
          f" {statistics.median(res[s, sv, 'default'][2] for s in seeds):.0f}")
print(f"\ncourses where the 1e-8 objectives differ ({len(differ)}), % above the lowest:")
for s in differ:
    objs = {sv: res[s, sv, "1e-8"][1] for sv in solvers}
    low = min(o for o in objs.values() if math.isfinite(o))
    print(f"  {s:>4} " + "  ".join(f"{sv} {rel(o, low) * 100:+.3f}" for sv, o in objs.items()))
PY
