#!/usr/bin/env bash
# One open-loop solve of every bundled course from its A* guess with each solver, at the default
# tolerances and at 1e-8, pinned to one core: status, iterations, QP iterations, time, objective.
# Run: bench/bench_open_loop.sh [path/to/quadnav]   SOLVERS="riccati ipopt sqp" selects solvers.
# IPOPT_VARIANTS="max_soc=0 bound_mult_init_method=mu-based,mu_init=0.01" adds, per course, IPOPT
# at 1e-8 with each variant's options (comma-separated) changed: which local optimum it reaches.
set -euo pipefail
Q=$(realpath "${1:-build/quadnav}")
cd "$(dirname "$0")/.."
solvers=${SOLVERS:-riccati ipopt sqp}
variants=${IPOPT_VARIANTS:-}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# shellcheck source=bench/tight_options.sh
source bench/tight_options.sh  # (from the repository root, above)
run() {  # run COURSE SOLVER LABEL TOL [extra options]: one solve, one row
  local c=$1 sv=$2 label=$3 tol=$4; shift 4
  local opts=""
  [ "$tol" = 1e-8 ] && opts="$(tight "--$sv") --max-iter 1000"
  # shellcheck disable=SC2086
  taskset -c 1 "$Q" solve "courses/$c.json" --solver "$sv" $opts "$@" --out "$tmp/s" \
    >/dev/null 2>&1 || true
  python3 - "$tmp/s/summary.json" "$c" "$label" "$tol" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:<9} {sys.argv[3]:<8} {sys.argv[4]:<6} {s['solver_status']:<14} "
      f"{s['iterations']:>5} {s.get('qp_iterations', 0):>6} {s['solve_time_s']:>9.3f} "
      f"{s['objective']:.8g}")
PY
}
printf '%-9s %-8s %-6s %-14s %5s %6s %9s %s\n' course solver tol status iter qp_it time_s objective
for c in default rotated flyover narrow10 maze; do
  for sv in $solvers; do
    for tol in default 1e-8; do run "$c" "$sv" "$sv" "$tol"; done
  done
  for v in $variants; do
    args=()
    IFS=, read -ra kvs <<< "$v"
    for kv in "${kvs[@]}"; do args+=(--ipopt "$kv"); done
    run "$c" ipopt "ipopt:$v" 1e-8 "${args[@]}"
  done
done
