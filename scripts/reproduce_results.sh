#!/usr/bin/env bash
# Regenerates the figures of docs/results.md from scratch (about 15 minutes on 2 cores).
# Usage: scripts/reproduce_results.sh [build/quadnav] [output dir]
set -euo pipefail
Q=${1:-build/quadnav}
D=${2:-build/results}
mkdir -p "$D"
# Sections 1-3 were measured with IPOPT (the default solver then); --solver ipopt keeps them
# reproducible. Section 5 compares the solvers.
echo "== 1. Section IX: 200 random courses, 1-10 obstacles, 20 % perturbation, default noise, A* guess"
"$Q" verify --runs 200 --obstacles 1-10 --perturb 0.2 --seed 2026 --solver ipopt --out "$D/astar.jsonl" 2>/dev/null || true
echo "== 2. Section VI: the same courses and flights with the straight-line guess"
"$Q" verify --runs 200 --obstacles 1-10 --perturb 0.2 --seed 2026 --guess straight --solver ipopt --out "$D/straight.jsonl" 2>/dev/null || true
echo "== 3. Table I: control effort with and without the effort term (seed 1, 20 % perturbation)"
echo "| course | effort weight | success | effort [N^2] | mean total thrust [N] | max total thrust [N] |"
echo "|---|---|---|---|---|---|"
for c in default flyover narrow10; do
  for w in 1000 0; do
    "$Q" fly "courses/$c.json" --perturb 0.2 --seed 1 --effort-weight "$w" --solver ipopt --out "$D/t1-$c-$w" >/dev/null 2>&1 || true
    python3 - "$D/t1-$c-$w" "$c" "$w" <<'PY'
import csv, json, sys
d, c, w = sys.argv[1:]
s = json.load(open(f"{d}/summary.json"))
rows = list(csv.DictReader(open(f"{d}/steps.csv")))
tot = [sum(float(r[f"u{i}"]) for i in range(1, 5)) for r in rows]
print(f"| {c} | {w} | {s['success']} | {s['effort']:.4g} | {sum(tot)/len(tot):.4f} | {s['max_total_thrust']:.4f} |")
PY
  done
done
echo "== 4. Table III: the four solvers in closed loop and open loop, exact vs limited-memory Hessian"
SOLVERS="riccati ipopt sqp rti" bench/bench_closed_loop.sh "$Q" 1 2 3 4 5
bench/bench_open_loop.sh "$Q"
for h in exact limited-memory; do
  printf "%s: " "$h"; "$Q" solve courses/default.json --solver ipopt --ipopt hessian_approximation=$h | head -1
done
echo "== 5. The solvers side by side: 200 random courses, 1-10 obstacles, 20 % perturbation (seed 1)"
for cfg in "ipopt none 1-10" "riccati none 1-10" "riccati 1 1-10" "riccati none 15-25" \
  "sqp none 1-10" "rti none 1-10" "rti 1 1-10"; do
  set -- $cfg
  echo "-- --solver $1 --delay $2 --obstacles $3"
  "$Q" verify --runs 200 --obstacles "$3" --perturb 0.2 --seed 1 --solver "$1" --delay "$2" \
    --out "$D/solvers-$1-$2-$3.jsonl" 2>/dev/null || true
done
echo "== 6. Faults: 200 random courses per fault and strength (seed 1)"
for cfg in "0.1 --rotor-fault 2:0.8@3.0" "0.1 --rotor-fault 2:0.6@3.0" "0.2 --wind 3" "0.2 --wind 6" \
  "0.2 --outliers 0.05" "0.2 --outliers 0.10" "0.2 --dropout 0.3" "0.2 --dropout 0.6" "0.3" "0.6"; do
  set -- $cfg
  p=$1; shift
  echo "-- --perturb $p $*"
  "$Q" verify --runs 200 --obstacles 1-10 --perturb "$p" --seed 1 "$@" \
    --out "$D/faults-$p-${1:-none}-${2:-}.jsonl" 2>/dev/null || true
done
echo "-- the same faults with the operating conditions estimated (--estimate), and the nominal batch"
for cfg in "0.1 rotors --rotor-fault 2:0.8@3.0" "0.1 rotors --rotor-fault 2:0.6@3.0" \
  "0.2 wind --wind 3" "0.2 wind --wind 6" "0.2 rotors,wind"; do
  set -- $cfg
  p=$1; e=$2; shift 2
  echo "-- --perturb $p --estimate $e $*"
  "$Q" verify --runs 200 --obstacles 1-10 --perturb "$p" --seed 1 --estimate "$e" "$@" \
    --out "$D/estimate-$p-$e-${1:-none}-${2:-}.jsonl" 2>/dev/null || true
done
"$Q" verify --merge "$D"/estimate-*.jsonl --report "$D/estimate.html" || true
