# A parent project that takes libhandtrack in with add_subdirectory() (FetchContent does the
# same), configured by the package.subdirectory.configure test (see ../PackageTest.cmake): the
# configure step fails if libhandtrack changed the parent's build settings or turned on its own
# tests, examples, benchmarks or install rules.
#
#   cmake -S tests/package/subdirectory -B <dir> -DHANDTRACK_SOURCE_DIR=<libhandtrack source>
cmake_minimum_required(VERSION 3.25)
project(handtrack_subdirectory_test LANGUAGES CXX)

if(NOT HANDTRACK_SOURCE_DIR)
  message(FATAL_ERROR "pass -DHANDTRACK_SOURCE_DIR=<libhandtrack source tree>")
endif()

# What the parent had before libhandtrack: the test configures without a build type.
set(_parent_build_type "${CMAKE_BUILD_TYPE}")

add_subdirectory(${HANDTRACK_SOURCE_DIR} handtrack)

set(_errors "")
if(NOT "${CMAKE_BUILD_TYPE}" STREQUAL "${_parent_build_type}")
  list(APPEND _errors "CMAKE_BUILD_TYPE changed from '${_parent_build_type}' to '${CMAKE_BUILD_TYPE}'")
endif()
if(DEFINED CACHE{BUILD_SHARED_LIBS})
  list(APPEND _errors "BUILD_SHARED_LIBS was added to the parent's cache ($CACHE{BUILD_SHARED_LIBS})")
endif()
foreach(option HANDTRACK_BUILD_TESTS HANDTRACK_BUILD_EXAMPLES HANDTRACK_BUILD_BENCHMARKS
    HANDTRACK_INSTALL)
  if(${option})
    list(APPEND _errors "${option} defaults to ${${option}} in a parent project, not OFF")
  endif()
endforeach()
foreach(target handtrack_tests handtrack_demo handtrack_bench)
  if(TARGET ${target})
    list(APPEND _errors "target ${target} is defined in a parent project")
  endif()
endforeach()
if(NOT TARGET handtrack::handtrack)
  list(APPEND _errors "no handtrack::handtrack target")
endif()
if(_errors)
  list(JOIN _errors "\n  " _text)
  message(FATAL_ERROR "libhandtrack as a subproject:\n  ${_text}")
endif()
message(STATUS "libhandtrack as a subproject: parent's build settings untouched, "
  "tests/examples/benchmarks/install rules off")

# The consumer a parent builds (ctest only configures: building it builds the whole library).
add_executable(app ${CMAKE_CURRENT_SOURCE_DIR}/../main.cpp)
target_link_libraries(app PRIVATE handtrack::handtrack)
