find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(quadnav_tests
  autodiff/test_second_order.cpp
  common/test_log.cpp
  app/test_process_pool.cpp
  ${PROJECT_SOURCE_DIR}/app/process_pool.cpp  # the unit verify runs its flights in
  model/test_dynamics.cpp
  course/test_course_reader.cpp
  course/test_course_warnings.cpp
  course/test_geometry.cpp
  course/test_trajectory_check.cpp
  course/test_generator.cpp
  planning/test_astar.cpp
  planning/test_path.cpp
  ocp/test_obstacle_constraint.cpp
  ocp/test_hover_lqr.cpp
  ocp/test_multiple_shooting_problem.cpp
  ocp/test_course_solves.cpp
  ocp/test_nmpc.cpp
  solvers/test_ipopt_solver.cpp
  solvers/test_riccati_recursion.cpp
  solvers/test_riccati_solver.cpp
  solvers/test_log_sum.cpp
  solvers/test_stage_pool.cpp
  solvers/test_stage_qp.cpp
  solvers/test_sqp_solver.cpp
  solvers/test_solver_factory.cpp
  estimation/test_ekf.cpp
  sim/test_closed_loop.cpp
  sim/test_faults.cpp
  sim/test_plant.cpp
  sim/test_condition_estimates.cpp
  report/test_reports.cpp
  regressions/test_regressions.cpp
)
target_link_libraries(quadnav_tests PRIVATE quadnav_core quadnav_ipopt GTest::gtest GTest::gtest_main)
target_compile_definitions(quadnav_tests PRIVATE QUADNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(quadnav_tests PRIVATE ${PROJECT_SOURCE_DIR})  # fuzz/fuzz_inputs.hpp
target_compile_options(quadnav_tests PRIVATE ${QUADNAV_WARNINGS})
gtest_discover_tests(quadnav_tests DISCOVERY_TIMEOUT 60)

# The program itself: exit codes and messages on bundled and broken courses.
add_test(NAME cli_exit_codes
  COMMAND ${CMAKE_COMMAND} -E env QUADNAV=$<TARGET_FILE:quadnav> SRC=${PROJECT_SOURCE_DIR}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_exit_codes.sh)

# A few hundred randomly mutated course files: no subcommand crashes, hangs or leaves output.
find_package(Python3 COMPONENTS Interpreter)
add_test(NAME cli_mutated_courses
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mutated_courses.py
          $<TARGET_FILE:quadnav> ${PROJECT_SOURCE_DIR}/courses 300)

# `cmake --install` into a temporary prefix, then a CMake consumer (examples/cmake-consumer) and a
# pkg-config consumer built against it and run.
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND} -E env BUILD=${PROJECT_BINARY_DIR} SRC=${PROJECT_SOURCE_DIR}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_install.sh)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600)

# The Python module, by Debian's pytest on Debian's interpreter.
if(TARGET quadnav_python)
  add_test(NAME python_module
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
            QUADNAV=$<TARGET_FILE:quadnav> SRC=${PROJECT_SOURCE_DIR}
            ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
endif()

# The course format's JSON Schema (docs/spec/course.schema.json) against bundled, generated and
# broken courses.
add_test(NAME course_schema
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_course_schema.py
          $<TARGET_FILE:quadnav> ${PROJECT_SOURCE_DIR})

# Formatting (STYLE.md): clang-format, Google base style, 100 columns.
# A missing clang-format fails the test (scripts/setup.sh installs it), it is never skipped.
add_test(NAME clang_format COMMAND ${CMAKE_COMMAND} -E env SRC=${PROJECT_SOURCE_DIR}
         bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh)

# Reports: a flight and a small batch, then each page opened in headless Chromium (offline; every
# plot and its traces checked; screenshots saved as build/report_flight.png, build/report_batch.png).
find_program(NODE node)
set(REPORT_DIR ${PROJECT_BINARY_DIR}/browser)
add_test(NAME report_flight_run
  COMMAND $<TARGET_FILE:quadnav> fly ${PROJECT_SOURCE_DIR}/courses/default.json --perturb 0.2
          --seed 3 --presolve 80 --out ${REPORT_DIR}/flight)
# The batch page from 4 real runs merged with two canned failures (tests/browser/failures.jsonl), so
# the failure lists and replay commands are rendered too; the canned lines come from a batch of
# other settings (3 m/s of wind), so the rate per batch setting is drawn as well.
add_test(NAME report_batch_run
  COMMAND $<TARGET_FILE:quadnav> verify --runs 4 --obstacles 1-4 --seed 7 --jobs 2
          --out ${REPORT_DIR}/batch.jsonl)
# failures.jsonl holds failed runs: the merge exits 1, as the batch would have, and writes the page.
add_test(NAME report_batch_merge
  COMMAND sh -c "\"$0\" verify --merge \"$1\" \"$2\" --report \"$3\"; test $? -eq 1"
          $<TARGET_FILE:quadnav> ${REPORT_DIR}/batch.jsonl
          ${CMAKE_CURRENT_SOURCE_DIR}/browser/failures.jsonl ${REPORT_DIR}/batch.html)
set_tests_properties(report_flight_run PROPERTIES FIXTURES_SETUP report_flight)
set_tests_properties(report_batch_run PROPERTIES FIXTURES_SETUP report_batch_runs)
set_tests_properties(report_batch_merge PROPERTIES FIXTURES_REQUIRED report_batch_runs
                                                   FIXTURES_SETUP report_batch)
add_test(NAME report_browser_flight
  COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_test.mjs ${PROJECT_SOURCE_DIR}/web
          ${REPORT_DIR}/flight/report.html flight ${PROJECT_BINARY_DIR}/report_flight.png
          ${REPORT_DIR}/flight/course.json)
add_test(NAME report_browser_batch
  COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_test.mjs ${PROJECT_SOURCE_DIR}/web
          ${REPORT_DIR}/batch.html batch ${PROJECT_BINARY_DIR}/report_batch.png 2)
set_tests_properties(report_browser_flight PROPERTIES FIXTURES_REQUIRED report_flight)
set_tests_properties(report_browser_batch PROPERTIES FIXTURES_REQUIRED report_batch)
