# Run by the package.install test (cmake -P): removes the previous test prefix and consumer build
# dirs, so that stale files cannot make the package tests pass, then installs the project.
#
#   -DHANDTRACK_BINARY_DIR=<project build dir>  -DHANDTRACK_PREFIX=<prefix to install into>
#   -DHANDTRACK_CONSUMER_BUILD_DIRS=<dir>|<dir>...  -DHANDTRACK_CONFIG=<config, may be empty>
foreach(var HANDTRACK_BINARY_DIR HANDTRACK_PREFIX)
  if(NOT ${var})
    message(FATAL_ERROR "CleanInstall.cmake: ${var} is not set")
  endif()
endforeach()

string(REPLACE "|" ";" _dirs "${HANDTRACK_CONSUMER_BUILD_DIRS}")
foreach(dir IN ITEMS ${HANDTRACK_PREFIX} ${_dirs})
  if(dir)
    file(REMOVE_RECURSE "${dir}")
  endif()
endforeach()

set(_install_cmd ${CMAKE_COMMAND} --install ${HANDTRACK_BINARY_DIR} --prefix ${HANDTRACK_PREFIX})
if(HANDTRACK_CONFIG)
  list(APPEND _install_cmd --config ${HANDTRACK_CONFIG})
endif()
execute_process(COMMAND ${_install_cmd} RESULT_VARIABLE _result)
if(NOT _result EQUAL 0)
  message(FATAL_ERROR "install into ${HANDTRACK_PREFIX} failed: ${_result}")
endif()
foreach(file include/handtrack/version.hpp include/handtrack/export.hpp)
  if(NOT EXISTS ${HANDTRACK_PREFIX}/${file})
    message(FATAL_ERROR "install did not produce ${HANDTRACK_PREFIX}/${file}")
  endif()
endforeach()
