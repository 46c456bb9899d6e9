cmake_minimum_required(VERSION 3.25)

project(handtrack
  VERSION 1.0.0
  DESCRIPTION "Model-based 3D tracking of hand articulations in RGB-D video"
  LANGUAGES CXX)

# Tests, examples, benchmarks and install rules default ON only when this is the
# top-level project, so that add_subdirectory() consumers get just the library.
set(HANDTRACK_IS_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
option(HANDTRACK_BUILD_TESTS "Build the GoogleTest suite" ${HANDTRACK_IS_TOP_LEVEL})
option(HANDTRACK_BUILD_EXAMPLES "Build the example programs" ${HANDTRACK_IS_TOP_LEVEL})
option(HANDTRACK_BUILD_BENCHMARKS "Build the benchmarks" ${HANDTRACK_IS_TOP_LEVEL})
option(HANDTRACK_INSTALL "Generate install rules" ${HANDTRACK_IS_TOP_LEVEL})
option(HANDTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HANDTRACK_TSAN "Build with ThreadSanitizer (tests/reliability/ci.sh runs the threaded tests so)" OFF)
# Off by default; CI (.ci/run) exports HANDTRACK_WERROR=ON so that the README's own command builds
# the project's targets with -Werror (the flag stays off CMake's compiler checks).
if(DEFINED ENV{HANDTRACK_WERROR})
  set(_handtrack_werror_default "$ENV{HANDTRACK_WERROR}")
else()
  set(_handtrack_werror_default OFF)
endif()
option(HANDTRACK_WERROR "Treat compiler warnings as errors (default: $HANDTRACK_WERROR, else OFF)"
  ${_handtrack_werror_default})

# Build defaults for a build of libhandtrack itself. A parent project that add_subdirectory()s or
# FetchContent()s it keeps its own: no BUILD_SHARED_LIBS cache entry is created for it and its
# (possibly empty) CMAKE_BUILD_TYPE is left alone (tests/package/subdirectory checks both).
if(HANDTRACK_IS_TOP_LEVEL)
  option(BUILD_SHARED_LIBS "Build shared libraries" OFF)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

# The settings below are normal variables of this directory scope: they reach libhandtrack's own
# targets, not a parent project's.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(HandtrackWarnings)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(Threads REQUIRED)
# Images in the public API (ObservationBuilder, SkinDetector, frame sources) are cv::Mat.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_subdirectory(src)

if(HANDTRACK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(HANDTRACK_BUILD_TESTS OR HANDTRACK_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(HANDTRACK_INSTALL)
  include(HandtrackInstall)
endif()
