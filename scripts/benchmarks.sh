#!/usr/bin/env bash
# Every command behind docs/benchmarks.md, in the order of the page, each pinned to one core.
# Usage: scripts/benchmarks.sh [build dir]   (from any directory; the build needs
# -DQUADNAV_BUILD_BENCH=ON, as `make bench` configures it)
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(realpath "${1:-$src/build}")
agg=(--benchmark_repetitions=3 --benchmark_report_aggregates_only=true)
echo "== Closed loop, the four solvers side by side (bench/bench_closed_loop.sh, seeds 1-5)"
SOLVERS="riccati ipopt sqp rti" "$src/bench/bench_closed_loop.sh" "$build/quadnav" 1 2 3 4 5
echo "== Open loop, every solver at default and tight tolerances"
"$src/bench/bench_open_loop.sh" "$build/quadnav"
echo "== Which optimum each solver reaches on 100 random courses, and the default tolerances' gap"
"$src/bench/bench_optima.sh" "$build/quadnav" 100
echo "== Time per iteration and cold solves, both solvers"
taskset -c 1 "$build/bench/bench_ocp" --benchmark_filter='SolverIteration|ColdSolve' "${agg[@]}"
echo "== One RTI step (preparation and feedback) at t = 0 on default and maze"
taskset -c 1 "$build/bench/bench_ocp" --benchmark_filter=RtiStep "${agg[@]}"
echo "== RK4 derivatives"
taskset -c 1 "$build/bench/bench_ocp" --benchmark_filter=Rk4 "${agg[@]}"
echo "== Planner: A* (5 repetitions)"
taskset -c 1 "$build/bench/bench_planner" --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_filter=AStar
