# A program that uses an installed quadnav: find_package, link quadnav::quadnav, fly a course.
#   cmake -S examples/cmake-consumer -B build-consumer -DCMAKE_PREFIX_PATH=<quadnav prefix>
#   cmake --build build-consumer && build-consumer/fly_course courses/default.json
cmake_minimum_required(VERSION 3.22)
project(quadnav_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(quadnav 0.1 REQUIRED)
add_executable(fly_course fly_course.cpp)
target_link_libraries(fly_course PRIVATE quadnav::quadnav)
