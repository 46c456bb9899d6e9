# ctest checks that the installed libhandtrack package works from an outside project.
#
# include()d from tests/CMakeLists.txt. Registers, chained by fixtures:
#
#   package.install    clean <build>/tests/package-prefix, then `cmake --install` the project there
#   package.configure  configure tests/package against that prefix (CMAKE_PREFIX_PATH)
#   package.build      build the consumer
#   package.run        run it; its output must contain the project version
#   package.version_rule  the version file accepts 1.0 and 1.<this minor>, not 0.x, 2.x or a newer minor
#
# and the same three steps against the build tree's package (handtrack_DIR=${PROJECT_BINARY_DIR}):
#
#   package.buildtree.configure, package.buildtree.build, package.buildtree.run
#
# The consumer is configured with the same generator, compiler and build type as this project.
# `ctest -R package.run` pulls in the steps it needs.
#
# And, install rules or not:
#
#   package.subdirectory.configure  configure tests/package/subdirectory, a parent project that
#                                   add_subdirectory()s this source tree without a build type: it
#                                   fails if libhandtrack set CMAKE_BUILD_TYPE or BUILD_SHARED_LIBS
#                                   for the parent or turned on its tests, examples, benchmarks or
#                                   install rules there (configure only: a build would compile
#                                   the whole library a second time)

set(_handtrack_subdir_args -G ${CMAKE_GENERATOR} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
if(CMAKE_GENERATOR_PLATFORM)
  list(APPEND _handtrack_subdir_args -A ${CMAKE_GENERATOR_PLATFORM})
endif()
if(CMAKE_GENERATOR_TOOLSET)
  list(APPEND _handtrack_subdir_args -T ${CMAKE_GENERATOR_TOOLSET})
endif()
if(CMAKE_MAKE_PROGRAM)
  list(APPEND _handtrack_subdir_args -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM})
endif()
if(Eigen3_DIR)
  list(APPEND _handtrack_subdir_args -DEigen3_DIR=${Eigen3_DIR})
endif()
# --fresh: a cache left by an earlier run must not hide an entry libhandtrack adds.
add_test(NAME package.subdirectory.configure
  COMMAND ${CMAKE_COMMAND} --fresh -S ${CMAKE_CURRENT_LIST_DIR}/subdirectory
    -B ${CMAKE_CURRENT_BINARY_DIR}/package-subdirectory-build ${_handtrack_subdir_args}
    -DHANDTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR})

if(NOT HANDTRACK_INSTALL)
  message(STATUS "HANDTRACK_INSTALL is OFF: skipping the find_package(handtrack) tests")
  return()
endif()

# SameMajorVersion as docs/api.md states it (VersionRule.cmake).
add_test(NAME package.version_rule
  COMMAND ${CMAKE_COMMAND} -DVERSION_FILE=${PROJECT_BINARY_DIR}/handtrackConfigVersion.cmake
    -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_LIST_DIR}/VersionRule.cmake)

set(_handtrack_pkg_source ${CMAKE_CURRENT_LIST_DIR})
set(_handtrack_pkg_prefix ${CMAKE_CURRENT_BINARY_DIR}/package-prefix)
set(_handtrack_pkg_build ${CMAKE_CURRENT_BINARY_DIR}/package-build)
set(_handtrack_pkg_buildtree_build ${CMAKE_CURRENT_BINARY_DIR}/package-buildtree-build)

# Settings forwarded to the consumer's configure step.
set(_handtrack_pkg_args
  -G ${CMAKE_GENERATOR}
  -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DCMAKE_BUILD_TYPE=$<CONFIG>
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(CMAKE_GENERATOR_PLATFORM)
  list(APPEND _handtrack_pkg_args -A ${CMAKE_GENERATOR_PLATFORM})
endif()
if(CMAKE_GENERATOR_TOOLSET)
  list(APPEND _handtrack_pkg_args -T ${CMAKE_GENERATOR_TOOLSET})
endif()
if(CMAKE_MAKE_PROGRAM)
  list(APPEND _handtrack_pkg_args -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM})
endif()
if(Eigen3_DIR)
  list(APPEND _handtrack_pkg_args -DEigen3_DIR=${Eigen3_DIR})
endif()
if(HANDTRACK_SANITIZE)
  # A sanitized static library needs the sanitizer runtime at the consumer's link step; the
  # installed package does not carry the project's (build-only) sanitizer flags.
  list(APPEND _handtrack_pkg_args
    "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -fno-omit-frame-pointer"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()

get_property(_handtrack_pkg_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(_handtrack_pkg_multi_config)
  set(_handtrack_pkg_exe_subdir "$<CONFIG>/")
else()
  set(_handtrack_pkg_exe_subdir "")
endif()

string(REPLACE "." "\\." _handtrack_pkg_version_regex "${PROJECT_VERSION}")

add_test(NAME package.install
  COMMAND ${CMAKE_COMMAND}
    -DHANDTRACK_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DHANDTRACK_PREFIX=${_handtrack_pkg_prefix}
    -DHANDTRACK_CONSUMER_BUILD_DIRS=${_handtrack_pkg_build}|${_handtrack_pkg_buildtree_build}
    -DHANDTRACK_CONFIG=$<CONFIG>
    -P ${_handtrack_pkg_source}/CleanInstall.cmake)
set_tests_properties(package.install PROPERTIES
  FIXTURES_SETUP handtrack_package_installed
  RESOURCE_LOCK handtrack_package_prefix)

# _handtrack_package_steps(<name prefix> <build dir> <fixture required> <configure args>...)
function(_handtrack_package_steps name build_dir requires)
  add_test(NAME ${name}.configure
    COMMAND ${CMAKE_COMMAND} -S ${_handtrack_pkg_source} -B ${build_dir}
      ${_handtrack_pkg_args} ${ARGN})
  set_tests_properties(${name}.configure PROPERTIES
    FIXTURES_REQUIRED "${requires}"
    FIXTURES_SETUP ${name}_configured)

  add_test(NAME ${name}.build
    COMMAND ${CMAKE_COMMAND} --build ${build_dir} --config $<CONFIG>)
  set_tests_properties(${name}.build PROPERTIES
    FIXTURES_REQUIRED "${requires};${name}_configured"
    FIXTURES_SETUP ${name}_built)

  add_test(NAME ${name}.run COMMAND ${build_dir}/${_handtrack_pkg_exe_subdir}app)
  set_tests_properties(${name}.run PROPERTIES
    FIXTURES_REQUIRED "${requires};${name}_built"
    PASS_REGULAR_EXPRESSION "libhandtrack ${_handtrack_pkg_version_regex}")
endfunction()

_handtrack_package_steps(package ${_handtrack_pkg_build} handtrack_package_installed
  -DCMAKE_PREFIX_PATH=${_handtrack_pkg_prefix}
  -DHANDTRACK_EXPECTED_DIR=${_handtrack_pkg_prefix}
  -DHANDTRACK_EXAMPLES_DIR=${_handtrack_pkg_prefix}/${CMAKE_INSTALL_DOCDIR}/examples)

# The build-tree package needs no install, but package.install wipes its build dir too, so it is
# required here to order the two (a clean build dir for every ctest run).
_handtrack_package_steps(package.buildtree ${_handtrack_pkg_buildtree_build}
  handtrack_package_installed
  -Dhandtrack_DIR=${PROJECT_BINARY_DIR}
  -DHANDTRACK_EXPECTED_DIR=${PROJECT_BINARY_DIR}
  -DHANDTRACK_EXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples)
