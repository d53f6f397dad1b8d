#!/usr/bin/env bash
# Whole closed loop (A* + NMPC steps + EKF) on the bundled courses, 20 % perturbation, default
# noise, one core (or CORES), each solver in the same run; prints min / median / max of the
# compute figures over the seeds and the ratio of the median total compute to IPOPT's.
# Run: bench/bench_closed_loop.sh [path/to/quadnav] [seeds...]   (default seeds 1..5)
# Extra options for every flight: FLY_OPTIONS="--delay 1" bench/bench_closed_loop.sh ...
# SOLVERS="riccati ipopt" (the default) selects the solvers (also sqp, rti).
# RICCATI_OPTIONS="threads=2" passes --riccati options to the riccati and rti flights alone;
# CORES=0,1 lets the flights use those cores (default: core 1 alone); the Riccati solver takes
# as many threads as it is given cores, at most 2.
set -euo pipefail
Q=$(realpath "${1:-build/quadnav}"); shift || true
cd "$(dirname "$0")/.."
seeds=${*:-1 2 3 4 5}
solvers=${SOLVERS:-riccati ipopt}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
printf '%-9s %-8s %-8s %-22s %-20s %-20s %-20s %-10s %s\n' course solver success \
  "total_s min/med/max" "p99_ms min/med/max" "max_ms min/med/max" "feedback_p99_ms" fallbacks \
  "deadline misses"
for c in default rotated flyover narrow10 maze; do
  for sv in $solvers; do
    for s in $seeds; do
      extra=()
      if [[ $sv == riccati || $sv == rti ]]; then
        for kv in ${RICCATI_OPTIONS:-}; do extra+=(--riccati "$kv"); done
      fi
      # shellcheck disable=SC2086
      taskset -c "${CORES:-1}" "$Q" fly "courses/$c.json" --perturb 0.2 --seed "$s" --solver "$sv" \
        ${FLY_OPTIONS:-} "${extra[@]}" --no-report --out "$tmp/$c-$sv-$s" >/dev/null 2>&1 || true
    done
  done
  python3 - "$tmp" "$c" "$solvers" $seeds <<'PY'
import json, sys, statistics as st
d, c, solvers, seeds = sys.argv[1], sys.argv[2], sys.argv[3].split(), sys.argv[4:]
med = {}
for sv in solvers:
    rs = [json.load(open(f"{d}/{c}-{sv}-{s}/summary.json")) for s in seeds]
    def f(key, scale=1.0):
        v = sorted(r["compute"][key] * scale for r in rs)
        return f"{v[0]:.3g}/{st.median(v):.3g}/{v[-1]:.3g}"
    med[sv] = st.median(r["compute"]["total_s"] for r in rs)
    ok = sum(r["success"] for r in rs)
    fb = sum(r["compute"]["fallbacks"] for r in rs)
    dm = sum(r["compute"].get("deadline_misses", 0) for r in rs)
    print(f"{c:<9} {sv:<8} {ok}/{len(rs):<6} {f('total_s'):<22} {f('step_p99_s', 1e3):<20} "
          f"{f('step_max_s', 1e3):<20} {f('feedback_p99_s', 1e3):<20} {fb:<10} {dm}")
if "ipopt" in med and len(med) > 1:
    for sv in solvers:
        if sv != "ipopt":
            print(f"{c:<9} {sv} needs {med['ipopt'] / med[sv]:.1f}x less total compute than ipopt (medians)")
PY
done
