#!/usr/bin/env bash
# Every C++ file is formatted by clang-format (.clang-format: Google base, 100 columns).
set -u
cd "${SRC:?}"
command -v clang-format >/dev/null || { echo "clang-format: not installed (scripts/setup.sh)"; exit 1; }
bad=$(find include src app tests bench fuzz python examples -name '*.hpp' -o -name '*.cpp' 2>/dev/null |
      xargs clang-format --dry-run 2>&1 | grep -c 'warning:' || true)
if [ "$bad" -ne 0 ]; then
  echo "clang-format: $bad places differ; run: clang-format -i \$(git ls-files '*.cpp' '*.hpp')"
  exit 1
fi
echo "clang-format: all files formatted"
