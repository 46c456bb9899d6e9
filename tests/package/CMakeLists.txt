# A stand-alone consumer of an installed (or build-tree) libhandtrack package, built by ctest
# (see PackageTest.cmake) to check that find_package(handtrack) works outside this source tree.
cmake_minimum_required(VERSION 3.16)
project(handtrack_package_test LANGUAGES CXX)

find_package(handtrack 0.1 REQUIRED)

# Guard against testing a stale or system-wide copy: the test passes the package it means.
if(DEFINED HANDTRACK_EXPECTED_DIR)
  get_filename_component(_found "${handtrack_DIR}" REALPATH)
  get_filename_component(_expected "${HANDTRACK_EXPECTED_DIR}" REALPATH)
  string(FIND "${_found}/" "${_expected}/" _pos)
  if(NOT _pos EQUAL 0)
    message(FATAL_ERROR "found handtrack in ${handtrack_DIR}, expected it under ${HANDTRACK_EXPECTED_DIR}")
  endif()
endif()
message(STATUS "Using handtrack ${handtrack_VERSION} from ${handtrack_DIR}")

add_executable(app main.cpp)
target_link_libraries(app PRIVATE handtrack::handtrack)
