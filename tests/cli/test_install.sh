#!/usr/bin/env bash
# Installs quadnav into a temporary prefix, then builds examples/cmake-consumer against it (CMake
# package) and a one-file program with pkg-config, and runs both on the default course.
# Needs BUILD (the build tree) and SRC (the source tree).
set -euo pipefail
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "${BUILD:?}" --prefix "$tmp/prefix" >/dev/null
for f in bin/quadnav include/quadnav/sim/closed_loop.hpp lib/libquadnav_core.a lib/libquadnav_ipopt.a \
         lib/cmake/quadnav/quadnavConfig.cmake lib/cmake/quadnav/quadnavConfigVersion.cmake \
         lib/pkgconfig/quadnav.pc; do
  [ -e "$tmp/prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
cmake -S "${SRC:?}/examples/cmake-consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/consumer" -j2 >/dev/null
"$tmp/consumer/fly_course" "$SRC/courses/default.json" 3
# pkg-config: the flags of quadnav.pc compile and link a program that plans a course.
cat > "$tmp/plan.cpp" <<'CPP'
#include <cstdio>
#include "quadnav/course/course_reader.hpp"
#include "quadnav/planning/path.hpp"
int main(int, char** argv) {
  const auto plan = quadnav::planCourse(quadnav::loadCourse(argv[1]), quadnav::PlannerOptions{});
  std::printf("planned %zu waypoints\n", plan.path.size());
  return plan.solved() ? 0 : 1;
}
CPP
PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig" c++ -O1 "$tmp/plan.cpp" -o "$tmp/plan" \
  $(PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig" pkg-config --cflags --libs quadnav)
"$tmp/plan" "$SRC/courses/default.json"
echo "install: package, CMake consumer and pkg-config consumer passed"
