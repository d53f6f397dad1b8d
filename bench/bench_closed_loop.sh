#!/usr/bin/env bash
# Whole closed loop (A* + NMPC steps + EKF) on the bundled courses, 20 % perturbation, default
# noise, one core; prints min / median / max of the compute figures over the seeds.
# Run: bench/bench_closed_loop.sh [build/quadnav] [seeds...]   (default seeds 1..5)
set -euo pipefail
Q=${1:-build/quadnav}; shift || true
seeds=${*:-1 2 3 4 5}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
printf '%-9s %-8s %-22s %-22s %-22s %s\n' course success "total_s min/med/max" "p99_ms min/med/max" "max_ms min/med/max" fallbacks
for c in default rotated flyover narrow10 maze; do
  for s in $seeds; do
    taskset -c 0 "$Q" fly "courses/$c.json" --perturb 0.2 --seed "$s" --out "$tmp/$c-$s" >/dev/null 2>&1 || true
  done
  python3 - "$tmp" "$c" $seeds <<'PY'
import json, sys, statistics as st
d, c, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
rs = [json.load(open(f"{d}/{c}-{s}/summary.json")) for s in seeds]
def f(key, scale=1.0):
    v = sorted(r["compute"][key] * scale for r in rs)
    return f"{v[0]:.3g}/{st.median(v):.3g}/{v[-1]:.3g}"
ok = sum(r["success"] for r in rs)
fb = sum(r["compute"]["fallbacks"] for r in rs)
print(f"{c:<9} {ok}/{len(rs):<6} {f('total_s'):<22} {f('step_p99_s', 1e3):<22} {f('step_max_s', 1e3):<22} {fb}")
PY
done
