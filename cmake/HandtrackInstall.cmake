# Install rules and package configuration for libhandtrack.
#
# Included from the top-level CMakeLists.txt (after src/, examples/ and tests/) when
# HANDTRACK_INSTALL is ON. It installs the library, its public and generated headers, the example
# programs and the documentation, and writes two copies of the CMake package:
#
#   <prefix>/${CMAKE_INSTALL_LIBDIR}/cmake/handtrack/   for find_package() on an installed tree
#   ${PROJECT_BINARY_DIR}/                               for find_package() on this build tree
#                                                        (point handtrack_DIR here)
#
# Consumers then write `find_package(handtrack 1.0 REQUIRED)` and link `handtrack::handtrack`.

include(CMakePackageConfigHelpers)
include(GNUInstallDirs)

set(HANDTRACK_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/handtrack
  CACHE STRING "Install directory of the handtrack CMake package, relative to the prefix")
mark_as_advanced(HANDTRACK_INSTALL_CMAKEDIR)

get_target_property(_handtrack_type handtrack TYPE)
if(_handtrack_type STREQUAL "STATIC_LIBRARY")
  set(_handtrack_is_static TRUE)
else()
  set(_handtrack_is_static FALSE)
endif()

# --- Dependencies that consumers must find --------------------------------------------------------
#
# One find_dependency() argument list per entry (entries separated by ";", arguments inside an
# entry by spaces). Extend these lists when a dependency is added to src/CMakeLists.txt:
#
#   HANDTRACK_PACKAGE_DEPENDENCIES         PUBLIC dependencies (their headers appear in ours), or
#                                          anything a shared library still needs from consumers.
#   HANDTRACK_PACKAGE_STATIC_DEPENDENCIES  PRIVATE link dependencies: a static library's export
#                                          names them as $<LINK_ONLY:...>, so consumers must be
#                                          able to resolve the imported targets.
#   HANDTRACK_PACKAGE_BUILD_TREE_DEPENDENCIES
#                                          extra ones for the build-tree package only: targets
#                                          linked through $<BUILD_INTERFACE:...> (header-only
#                                          nlohmann_json) vanish from the installed export but stay
#                                          in the build-tree one.
#
# e.g. later: list(APPEND HANDTRACK_PACKAGE_STATIC_DEPENDENCIES "OpenCV 4 COMPONENTS core imgproc")
#             list(APPEND HANDTRACK_PACKAGE_STATIC_DEPENDENCIES "OpenGL COMPONENTS EGL OpenGL")
list(APPEND HANDTRACK_PACKAGE_DEPENDENCIES "Eigen3 3.3 NO_MODULE")
list(APPEND HANDTRACK_PACKAGE_DEPENDENCIES "OpenCV 4 COMPONENTS core imgproc imgcodecs")
list(APPEND HANDTRACK_PACKAGE_STATIC_DEPENDENCIES "Threads")
list(APPEND HANDTRACK_PACKAGE_BUILD_TREE_DEPENDENCIES "nlohmann_json 3.9")
if(HANDTRACK_WITH_GL)  # the GL backend links libEGL privately and GLM through BUILD_INTERFACE
  list(APPEND HANDTRACK_PACKAGE_STATIC_DEPENDENCIES "OpenGL COMPONENTS EGL")
  list(APPEND HANDTRACK_PACKAGE_BUILD_TREE_DEPENDENCIES "glm CONFIG")
endif()
if(HANDTRACK_WITH_OPENNI2)  # the .oni source links OpenNI2::OpenNI2 privately
  list(APPEND HANDTRACK_PACKAGE_STATIC_DEPENDENCIES "OpenNI2")
endif()

# Find modules of this project that the find_dependency() calls need: handtrackConfig.cmake puts
# its own folder first on CMAKE_MODULE_PATH for those calls, and each package (installed, build
# tree) carries a copy there.
set(_handtrack_package_modules "")
foreach(dep IN LISTS HANDTRACK_PACKAGE_DEPENDENCIES HANDTRACK_PACKAGE_STATIC_DEPENDENCIES)
  string(REGEX MATCH "^[^ ]+" _handtrack_dep_name "${dep}")
  if(EXISTS ${PROJECT_SOURCE_DIR}/cmake/Find${_handtrack_dep_name}.cmake)
    list(APPEND _handtrack_package_modules ${PROJECT_SOURCE_DIR}/cmake/Find${_handtrack_dep_name}.cmake)
  endif()
endforeach()
unset(_handtrack_dep_name)

function(_handtrack_find_dependency_lines out_var)
  set(lines "")
  foreach(dep IN LISTS ARGN)
    string(APPEND lines "find_dependency(${dep})\n")
  endforeach()
  set(${out_var} "${lines}" PARENT_SCOPE)
endfunction()

set(_handtrack_install_deps ${HANDTRACK_PACKAGE_DEPENDENCIES})
if(_handtrack_is_static)
  list(APPEND _handtrack_install_deps ${HANDTRACK_PACKAGE_STATIC_DEPENDENCIES})
endif()
set(_handtrack_build_tree_deps ${_handtrack_install_deps})
if(_handtrack_is_static)
  list(APPEND _handtrack_build_tree_deps ${HANDTRACK_PACKAGE_BUILD_TREE_DEPENDENCIES})
endif()

# --- Library and headers --------------------------------------------------------------------------

install(TARGETS handtrack
  EXPORT handtrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT handtrack_development
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT handtrack_runtime
    NAMELINK_COMPONENT handtrack_development
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT handtrack_runtime)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/handtrack/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/handtrack
  COMPONENT handtrack_development
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")

install(FILES
    ${PROJECT_BINARY_DIR}/include/handtrack/export.hpp
    ${PROJECT_BINARY_DIR}/include/handtrack/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/handtrack
  COMPONENT handtrack_development)

# --- CMake package (installed tree) ---------------------------------------------------------------

install(EXPORT handtrackTargets
  NAMESPACE handtrack::
  FILE handtrackTargets.cmake
  DESTINATION ${HANDTRACK_INSTALL_CMAKEDIR}
  COMPONENT handtrack_development)

_handtrack_find_dependency_lines(HANDTRACK_FIND_DEPENDENCIES ${_handtrack_install_deps})
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/handtrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake-package/handtrackConfig.cmake
  INSTALL_DESTINATION ${HANDTRACK_INSTALL_CMAKEDIR})

write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/handtrackConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)

install(FILES
    ${PROJECT_BINARY_DIR}/cmake-package/handtrackConfig.cmake
    ${PROJECT_BINARY_DIR}/handtrackConfigVersion.cmake
    ${_handtrack_package_modules}
  DESTINATION ${HANDTRACK_INSTALL_CMAKEDIR}
  COMPONENT handtrack_development)

# --- CMake package (build tree) -------------------------------------------------------------------
#
# Lets another project use this build without installing it: -Dhandtrack_DIR=<this build dir>.
# The warning-flags target is linked privately through $<BUILD_INTERFACE:...>, which a build-tree
# export keeps, so it is exported here too (as handtrack::handtrack_warnings; a static library
# only carries it as $<LINK_ONLY:...>, i.e. just its link options such as the sanitizer runtime).
# It is not part of the installed package.
set(_handtrack_build_tree_targets handtrack)
if(TARGET handtrack_warnings)
  list(APPEND _handtrack_build_tree_targets handtrack_warnings)
endif()
export(TARGETS ${_handtrack_build_tree_targets}
  NAMESPACE handtrack::
  FILE ${PROJECT_BINARY_DIR}/handtrackTargets.cmake)

_handtrack_find_dependency_lines(HANDTRACK_FIND_DEPENDENCIES ${_handtrack_build_tree_deps})
foreach(module IN LISTS _handtrack_package_modules)
  configure_file(${module} ${PROJECT_BINARY_DIR} COPYONLY)
endforeach()
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/handtrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/handtrackConfig.cmake
  INSTALL_DESTINATION ${PROJECT_BINARY_DIR}
  INSTALL_PREFIX ${PROJECT_BINARY_DIR})

# --- Example programs -----------------------------------------------------------------------------
#
# handtrack_install_example(<target>...) installs example executables to ${CMAKE_INSTALL_BINDIR}
# with an RPATH that finds a shared libhandtrack in ${CMAKE_INSTALL_LIBDIR}. Every executable
# target defined under examples/ is installed automatically below (this file is included after
# examples/ has been processed), so examples/CMakeLists.txt need not call it; set the target
# property HANDTRACK_NO_INSTALL to TRUE on an example that should not be installed.
function(handtrack_install_example)
  file(RELATIVE_PATH _rel ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
  foreach(target IN LISTS ARGN)
    if(APPLE)
      set_property(TARGET ${target} APPEND PROPERTY INSTALL_RPATH "@loader_path/${_rel}")
    elseif(UNIX)
      set_property(TARGET ${target} APPEND PROPERTY INSTALL_RPATH "$ORIGIN/${_rel}")
    endif()
    install(TARGETS ${target}
      RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
      COMPONENT handtrack_examples)
  endforeach()
endfunction()

function(_handtrack_collect_executables dir out_var)
  set(result "")
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    get_target_property(skip ${target} HANDTRACK_NO_INSTALL)
    if(type STREQUAL "EXECUTABLE" AND NOT skip)
      list(APPEND result ${target})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(subdir IN LISTS subdirs)
    _handtrack_collect_executables(${subdir} sub_result)
    list(APPEND result ${sub_result})
  endforeach()
  set(${out_var} ${result} PARENT_SCOPE)
endfunction()

if(HANDTRACK_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  _handtrack_collect_executables(${PROJECT_SOURCE_DIR}/examples _handtrack_examples)
  if(_handtrack_examples)
    handtrack_install_example(${_handtrack_examples})
  endif()
endif()

# The examples' sources too, so users can copy and build them against the installed package
# (tests/package builds handtrack_track and handtrack_segment from this copy).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/
  DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples
  COMPONENT handtrack_documentation
  FILES_MATCHING PATTERN "*.cpp" PATTERN "*.hpp" PATTERN "CMakeLists.txt" EXCLUDE)

# --- Documentation --------------------------------------------------------------------------------

install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/README.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR}
  COMPONENT handtrack_documentation
  OPTIONAL)
if(EXISTS ${PROJECT_SOURCE_DIR}/docs)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/
    DESTINATION ${CMAKE_INSTALL_DOCDIR}
    COMPONENT handtrack_documentation)
endif()

unset(_handtrack_type)
unset(_handtrack_is_static)
unset(_handtrack_install_deps)
unset(_handtrack_build_tree_deps)
unset(_handtrack_build_tree_targets)
unset(_handtrack_package_modules)
unset(_handtrack_examples)
