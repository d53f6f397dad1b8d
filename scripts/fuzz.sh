#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ side by side for SECONDS each (default 60) from a seed corpus
# of the bundled courses and the regression inputs. A crash leaves its input in BUILD/artifacts/
# and fails; fix the bug, then add the input to tests/regressions/<course|planner>/ so the test
# suite (FuzzRegressions) keeps it fixed.
# Usage: scripts/fuzz.sh BUILD_DIR [SECONDS]
set -euo pipefail
build=${1:?usage: scripts/fuzz.sh BUILD_DIR [SECONDS]}
seconds=${2:-60}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$build/artifacts"
fuzz_one() {  # fuzz_one TARGET KIND
  local target=$1 kind=$2 corpus="$build/corpus/$1"
  mkdir -p "$corpus"
  cp "$src"/courses/*.json "$src"/tests/regressions/"$kind"/* "$corpus/"
  "$build/fuzz/$target" "$corpus" -dict="$src/fuzz/course.dict" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$target-" >"$build/$target.log" 2>&1
}
echo "fuzz: fuzz_course_parser and fuzz_planner, $seconds s each"
fuzz_one fuzz_course_parser course & p1=$!
fuzz_one fuzz_planner planner & p2=$!
status=0
for t in fuzz_course_parser:$p1 fuzz_planner:$p2; do
  name=${t%%:*}
  if wait "${t##*:}"; then
    echo "fuzz: $name ok: $(grep -E '^stat::number_of_executed_units' "$build/$name.log" |
      awk '{print $2}') inputs, $(grep -oE 'cov: [0-9]+' "$build/$name.log" | tail -1)"
  else
    echo "fuzz: $name FAILED; input(s) in $build/artifacts/:"
    ls "$build/artifacts/" | grep "^$name-" || true
    grep -v -E "^#[0-9]+" "$build/$name.log" | tail -25
    status=1
  fi
done
exit $status
