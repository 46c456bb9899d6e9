# A stand-alone consumer of an installed (or build-tree) libhandtrack package, built by ctest
# (see PackageTest.cmake) to check that find_package(handtrack) works outside this source tree.
cmake_minimum_required(VERSION 3.16)
project(handtrack_package_test LANGUAGES CXX)

find_package(handtrack 1.0 REQUIRED)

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

# The example programs, built from their sources against this package as a user would: from the
# installed copy (<prefix>/share/doc/handtrack/examples) or the source tree's examples/.
if(DEFINED HANDTRACK_EXAMPLES_DIR)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3.9 REQUIRED)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  foreach(example handtrack_track handtrack_segment)
    add_executable(${example} ${HANDTRACK_EXAMPLES_DIR}/${example}.cpp)
    target_link_libraries(${example} PRIVATE handtrack::handtrack CLI11::CLI11
      nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc opencv_videoio)
  endforeach()
endif()
