# libFuzzer targets (clang): course reader + validator, and the planner on parsed courses.
# Built alone (make fuzz): the course and planning sources are compiled with coverage
# instrumentation, AddressSanitizer and UndefinedBehaviorSanitizer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "QUADNAV_FUZZ needs clang (CXX=clang++), got ${CMAKE_CXX_COMPILER_ID}")
endif()
set(FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
               -fno-omit-frame-pointer)
add_library(quadnav_fuzz_core STATIC
  ${PROJECT_SOURCE_DIR}/src/model/parameters.cpp
  ${PROJECT_SOURCE_DIR}/src/course/course.cpp
  ${PROJECT_SOURCE_DIR}/src/course/course_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/course/json_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/course/geometry.cpp
  ${PROJECT_SOURCE_DIR}/src/course/trajectory_check.cpp
  ${PROJECT_SOURCE_DIR}/src/planning/occupancy_grid.cpp
  ${PROJECT_SOURCE_DIR}/src/planning/astar.cpp
  ${PROJECT_SOURCE_DIR}/src/planning/path.cpp
)
target_include_directories(quadnav_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(quadnav_fuzz_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(quadnav_fuzz_core PUBLIC ${FUZZ_FLAGS})
target_link_options(quadnav_fuzz_core PUBLIC -fsanitize=address,undefined)
foreach(target fuzz_course_parser fuzz_planner)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE quadnav_fuzz_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
