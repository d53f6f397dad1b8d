find_package(benchmark REQUIRED)
add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE quadnav_core benchmark::benchmark)
target_compile_definitions(bench_planner PRIVATE QUADNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_ocp bench_ocp.cpp)
target_link_libraries(bench_ocp PRIVATE quadnav_core quadnav_ipopt benchmark::benchmark)
target_compile_definitions(bench_ocp PRIVATE QUADNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(bench_ocp PRIVATE ${PROJECT_SOURCE_DIR})  # tests/random_riccati_qp.hpp
