find_package(benchmark REQUIRED)
add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE quadnav_core benchmark::benchmark)
target_compile_definitions(bench_planner PRIVATE QUADNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
