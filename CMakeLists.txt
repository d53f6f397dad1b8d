cmake_minimum_required(VERSION 3.22)
project(quadnav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The libraries are static; position-independent so that shared modules can link them.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QUADNAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUADNAV_BUILD_BENCH "Build the Google Benchmark executables" OFF)
set(QUADNAV_SANITIZE "" CACHE STRING
    "Sanitizers for every target, e.g. address,undefined (make test-sanitize)")
option(QUADNAV_FUZZ "Build the libFuzzer targets of fuzz/ (clang only; make fuzz)" OFF)
option(QUADNAV_BUILD_PYTHON "Build the Python module (pybind11 and numpy from Debian)" ON)
option(QUADNAV_NATIVE
       "Compile for this machine's processor (-march=native); the package's users get the flag" OFF)

if(QUADNAV_SANITIZE)
  # Every finding is fatal: UBSan does not recover, so a test cannot pass over undefined behaviour.
  add_compile_options(-fsanitize=${QUADNAV_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${QUADNAV_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)

# -Wno-restrict: GCC 12 false positive in std::string concatenation (GCC bug 105329).
set(QUADNAV_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter -Wno-restrict)
if(QUADNAV_NATIVE)
  # GCC 12 warns of uninitialised values inside its own AVX-512 intrinsics as Eigen calls them
  # (a false positive of its headers, not of this code; the portable builds — sanitizers, fuzz —
  # keep both warnings).
  set(QUADNAV_NO_INTRINSICS_WARNINGS -Wno-uninitialized -Wno-maybe-uninitialized)
  list(APPEND QUADNAV_WARNINGS ${QUADNAV_NO_INTRINSICS_WARNINGS})
endif()

if(QUADNAV_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# Core library: everything except the IPOPT backend.
add_library(quadnav_core
  src/model/parameters.cpp
  src/model/dynamics.cpp
  src/model/discrete_derivatives.cpp
  src/course/course.cpp
  src/course/course_reader.cpp
  src/course/course_warnings.cpp
  src/course/json_reader.cpp
  src/course/geometry.cpp
  src/course/trajectory_check.cpp
  src/course/generator.cpp
  src/planning/occupancy_grid.cpp
  src/planning/astar.cpp
  src/planning/path.cpp
  src/planning/initial_guess.cpp
  src/ocp/obstacle_constraint.cpp
  src/ocp/stage_ocp.cpp
  src/ocp/multiple_shooting_problem.cpp
  src/ocp/nmpc.cpp
  src/ocp/solution_check.cpp
  src/ocp/open_loop.cpp
  src/ocp/hover_lqr.cpp
  src/solvers/nlp.cpp
  src/solvers/riccati_recursion.cpp
  src/solvers/riccati_iterate.cpp
  src/solvers/riccati_iterate_sqp.cpp
  src/solvers/riccati_iterate_layout.cpp
  src/solvers/riccati_solver.cpp
  src/solvers/stage_pool.cpp
  src/solvers/stage_qp.cpp
  src/solvers/stage_qp_elastic.cpp
  src/solvers/sqp_solver.cpp
  src/report/files.cpp
  src/report/csv.cpp
  src/common/log.cpp
  src/report/html_page.cpp
  src/report/flight_report.cpp
  src/report/batch_report.cpp
  src/estimation/ekf.cpp
  src/sim/plant.cpp
  src/sim/flight_check.cpp
  src/sim/closed_loop.cpp
  src/sim/faults.cpp
  src/sim/flight_files.cpp
  src/sim/identification.cpp
)
target_include_directories(quadnav_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(quadnav_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(quadnav_core PRIVATE ${QUADNAV_WARNINGS})
if(QUADNAV_NATIVE)
  # Eigen's fixed-size types are aligned for the widest vectors the compiler may use (16 bytes
  # with SSE2, 64 with AVX-512): code that shares them must be compiled alike, so the flag is
  # PUBLIC, exported with the CMake targets and written into the pkg-config files' Cflags.
  target_compile_options(quadnav_core PUBLIC -march=native)
  set(QUADNAV_PC_CFLAGS " -march=native")
endif()
set_target_properties(quadnav_core PROPERTIES EXPORT_NAME quadnav)
add_library(quadnav::quadnav ALIAS quadnav_core)

# The IPOPT backend and the solvers by name, their own target (the core library does not
# depend on IPOPT).
add_library(quadnav_ipopt src/solvers/ipopt_solver.cpp src/solvers/solver_factory.cpp)
target_link_libraries(quadnav_ipopt PUBLIC quadnav_core PRIVATE PkgConfig::IPOPT)
target_compile_options(quadnav_ipopt PRIVATE ${QUADNAV_WARNINGS})
set_target_properties(quadnav_ipopt PROPERTIES EXPORT_NAME ipopt)
add_library(quadnav::ipopt ALIAS quadnav_ipopt)

add_executable(quadnav
  app/main.cpp
  app/control_options.cpp
  app/cmd_check.cpp
  app/cmd_plan.cpp
  app/cmd_solve.cpp
  app/cmd_fly.cpp
  app/cmd_generate.cpp
  app/cmd_verify.cpp
  app/verify_results.cpp
  app/process_pool.cpp
  app/cmd_report.cpp
  app/limits.cpp
  app/validators.cpp
)
target_link_libraries(quadnav PRIVATE quadnav_core quadnav_ipopt CLI11::CLI11)
target_compile_definitions(quadnav PRIVATE QUADNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(quadnav PRIVATE ${QUADNAV_WARNINGS})
set_target_properties(quadnav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Report assets, staged next to the program (build/share/quadnav) where loadReportAssets() finds
# them: the page script and style from web/, plotly.js as fetched by npm from web/package-lock.json.
set(QUADNAV_PLOTLY ${PROJECT_SOURCE_DIR}/web/node_modules/plotly.js-dist-min/plotly.min.js)
set(QUADNAV_SHARE ${PROJECT_BINARY_DIR}/share/quadnav)
if(EXISTS ${QUADNAV_PLOTLY})
  set(QUADNAV_ASSETS ${PROJECT_SOURCE_DIR}/web/report.js ${PROJECT_SOURCE_DIR}/web/report.css
                     ${QUADNAV_PLOTLY})
  set(QUADNAV_STAGED ${QUADNAV_SHARE}/report.js ${QUADNAV_SHARE}/report.css
                     ${QUADNAV_SHARE}/plotly.min.js)
  add_custom_command(OUTPUT ${QUADNAV_STAGED}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${QUADNAV_SHARE}
    COMMAND ${CMAKE_COMMAND} -E copy ${QUADNAV_ASSETS} ${QUADNAV_SHARE}
    DEPENDS ${QUADNAV_ASSETS}
    COMMENT "Staging report assets in share/quadnav")
  add_custom_target(quadnav_assets ALL DEPENDS ${QUADNAV_STAGED})
  install(FILES ${QUADNAV_ASSETS} DESTINATION ${CMAKE_INSTALL_DATADIR}/quadnav)
else()
  message(WARNING "plotly.js not found (${QUADNAV_PLOTLY}): run scripts/setup.sh (npm ci in "
                  "web/); quadnav will fly but write no report")
endif()
install(TARGETS quadnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The installed package: headers, libraries, CMake config (find_package(quadnav): targets
# quadnav::quadnav, and quadnav::ipopt as the component "ipopt") and pkg-config files.
install(TARGETS quadnav_core quadnav_ipopt EXPORT quadnavTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/quadnav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(QUADNAV_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/quadnav)
install(EXPORT quadnavTargets NAMESPACE quadnav:: DESTINATION ${QUADNAV_CMAKE_DIR})
configure_package_config_file(cmake/quadnavConfig.cmake.in
  ${PROJECT_BINARY_DIR}/quadnavConfig.cmake INSTALL_DESTINATION ${QUADNAV_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/quadnavConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/quadnavConfig.cmake
              ${PROJECT_BINARY_DIR}/quadnavConfigVersion.cmake DESTINATION ${QUADNAV_CMAKE_DIR})
file(RELATIVE_PATH QUADNAV_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
foreach(pc quadnav quadnav-ipopt)
  configure_file(cmake/${pc}.pc.in ${PROJECT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

# The Python module `quadnav` (python/quadnav_module.cpp), built into build/python: use it with
# PYTHONPATH=build/python. Debian's interpreter, where apt puts pybind11 and numpy, unless
# Python_EXECUTABLE is given.
if(QUADNAV_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG)
  if(pybind11_FOUND)
    pybind11_add_module(quadnav_python python/quadnav_module.cpp)
    target_link_libraries(quadnav_python PRIVATE quadnav_core quadnav_ipopt)
    target_compile_options(quadnav_python PRIVATE ${QUADNAV_WARNINGS})
    if(QUADNAV_NATIVE)
      # pybind11 links the module with -flto: the link step compiles again and warns again of
      # the AVX-512 intrinsics' uninitialised values (see QUADNAV_WARNINGS).
      target_link_options(quadnav_python PRIVATE ${QUADNAV_NO_INTRINSICS_WARNINGS})
    endif()
    set_target_properties(quadnav_python PROPERTIES OUTPUT_NAME quadnav
                          LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
    install(TARGETS quadnav_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
  else()
    message(WARNING "pybind11 not found: no Python module (scripts/setup.sh installs it)")
  endif()
endif()

if(QUADNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADNAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
