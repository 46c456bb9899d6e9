# FindOpenNI2
# -----------
#
# Finds OpenNI 2 (Debian/Ubuntu: libopenni2-dev), for libhandtrack's .oni frame source
# (src/CMakeLists.txt), its handtrack_live_openni2 example (examples/CMakeLists.txt) and, for a
# static libhandtrack built with it, the installed handtrack package (handtrackConfig.cmake
# find_dependency()s it through this file, installed beside it).
#
# Imported target:
#
#   OpenNI2::OpenNI2       the library, with its include directory (OpenNI.h)
#
# Result variables:
#
#   OpenNI2_FOUND          true when the header and the library were found
#   OpenNI2_VERSION        major.minor.maintenance.build, from OniVersion.h (else pkg-config's)
#   OpenNI2_INCLUDE_DIRS   the directory of OpenNI.h
#   OpenNI2_LIBRARIES      the library
#
# Cache variables (set them to point at another copy):
#
#   OpenNI2_INCLUDE_DIR    the directory of OpenNI.h
#   OpenNI2_LIBRARY        the library (libOpenNI2)
#
# pkg-config's libopenni2.pc, when there, only gives the search hints.

find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(PC_OpenNI2 QUIET libopenni2)
endif()

find_path(OpenNI2_INCLUDE_DIR OpenNI.h
  HINTS ${PC_OpenNI2_INCLUDEDIR} ${PC_OpenNI2_INCLUDE_DIRS}
  PATH_SUFFIXES openni2)
find_library(OpenNI2_LIBRARY NAMES OpenNI2
  HINTS ${PC_OpenNI2_LIBDIR} ${PC_OpenNI2_LIBRARY_DIRS})
mark_as_advanced(OpenNI2_INCLUDE_DIR OpenNI2_LIBRARY)

unset(OpenNI2_VERSION)
if(OpenNI2_INCLUDE_DIR AND EXISTS "${OpenNI2_INCLUDE_DIR}/OniVersion.h")
  file(STRINGS "${OpenNI2_INCLUDE_DIR}/OniVersion.h" _openni2_version_lines
    REGEX "^#define[ \t]+ONI_VERSION_(MAJOR|MINOR|MAINTENANCE|BUILD)[ \t]+[0-9]+")
  foreach(_openni2_part MAJOR MINOR MAINTENANCE BUILD)
    string(REGEX MATCH "ONI_VERSION_${_openni2_part}[ \t]+([0-9]+)" _openni2_match
      "${_openni2_version_lines}")
    set(_openni2_${_openni2_part} "${CMAKE_MATCH_1}")
  endforeach()
  if(NOT "${_openni2_MAJOR}" STREQUAL "" AND NOT "${_openni2_MINOR}" STREQUAL "")
    set(OpenNI2_VERSION "${_openni2_MAJOR}.${_openni2_MINOR}")
    foreach(_openni2_part MAINTENANCE BUILD)
      if(NOT "${_openni2_${_openni2_part}}" STREQUAL "")
        string(APPEND OpenNI2_VERSION ".${_openni2_${_openni2_part}}")
      endif()
    endforeach()
  endif()
  foreach(_openni2_var version_lines match part MAJOR MINOR MAINTENANCE BUILD)
    unset(_openni2_${_openni2_var})
  endforeach()
endif()
if(NOT OpenNI2_VERSION AND PC_OpenNI2_VERSION)
  set(OpenNI2_VERSION "${PC_OpenNI2_VERSION}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenNI2
  REQUIRED_VARS OpenNI2_LIBRARY OpenNI2_INCLUDE_DIR
  VERSION_VAR OpenNI2_VERSION)

if(OpenNI2_FOUND)
  set(OpenNI2_INCLUDE_DIRS "${OpenNI2_INCLUDE_DIR}")
  set(OpenNI2_LIBRARIES "${OpenNI2_LIBRARY}")
  if(NOT TARGET OpenNI2::OpenNI2)
    # Its include directory is a system one for consumers: OpenNI2's headers are not
    # warning-clean.
    add_library(OpenNI2::OpenNI2 UNKNOWN IMPORTED)
    set_target_properties(OpenNI2::OpenNI2 PROPERTIES
      IMPORTED_LOCATION "${OpenNI2_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${OpenNI2_INCLUDE_DIR}")
  endif()
endif()
