find_package(CLI11 REQUIRED)

add_executable(handtrack_demo handtrack_demo.cpp)
target_link_libraries(handtrack_demo PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json opencv_imgcodecs handtrack_warnings)

# Tracking and segmenting recordings (frame sources of include/handtrack/io).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_executable(handtrack_track handtrack_track.cpp)
target_link_libraries(handtrack_track PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json opencv_imgcodecs opencv_videoio handtrack_warnings)
# Fitting the model's shape to the user's hand (docs/calibration.md).
add_executable(handtrack_calibrate handtrack_calibrate.cpp)
target_link_libraries(handtrack_calibrate PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json handtrack_warnings)
add_executable(handtrack_segment handtrack_segment.cpp)
target_link_libraries(handtrack_segment PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc handtrack_warnings)

# The paper's quantitative evaluation (Fig. 2); see docs/results.md.
# Its PNG plots are drawn in-process with OpenCV (plot.hpp, reproduce_plots.hpp).
add_executable(handtrack_reproduce handtrack_reproduce.cpp reproduce_plots.cpp plot.cpp)
target_link_libraries(handtrack_reproduce PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs handtrack_warnings)

# --- live sensors ---
# handtrack_live_freenect (Kinect v1 through libfreenect, Debian's libfreenect-dev) and
# handtrack_live_openni2 (OpenNI2 sensors, libopenni2-dev), each built only when its library is
# found (OpenNI2: when libhandtrack is built with it, HANDTRACK_WITH_OPENNI2, whose experimental
# io::OpenNI2Device the program uses). Both share live_common.hpp; the on-screen window needs OpenCV's highgui (headless
# without it).
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(HANDTRACK_PC_FREENECT QUIET libfreenect)
endif()
find_path(HANDTRACK_FREENECT_INCLUDE_DIR libfreenect.h
  HINTS ${HANDTRACK_PC_FREENECT_INCLUDE_DIRS} PATH_SUFFIXES libfreenect)
find_library(HANDTRACK_FREENECT_LIBRARY NAMES freenect HINTS ${HANDTRACK_PC_FREENECT_LIBRARY_DIRS})
mark_as_advanced(HANDTRACK_FREENECT_INCLUDE_DIR HANDTRACK_FREENECT_LIBRARY)
find_package(OpenCV 4 QUIET COMPONENTS highgui)

# handtrack_live_example(<target> <source> <sensor library> [<include dir>]) (OpenNI2 comes
# through libhandtrack itself)
function(handtrack_live_example target source library)
  add_executable(${target} ${source})
  # The sensor headers are not warning-clean: include them as system headers (an imported
  # target's are already).
  if(ARGC GREATER 3)
    target_include_directories(${target} SYSTEM PRIVATE ${ARGV3})
  endif()
  target_link_libraries(${target} PRIVATE handtrack::handtrack CLI11::CLI11 ${library}
    Threads::Threads opencv_imgproc opencv_imgcodecs handtrack_warnings)
  if(TARGET opencv_highgui)
    target_link_libraries(${target} PRIVATE opencv_highgui)
    target_compile_definitions(${target} PRIVATE HANDTRACK_LIVE_HAVE_HIGHGUI)
  endif()
endfunction()

if(HANDTRACK_FREENECT_INCLUDE_DIR AND HANDTRACK_FREENECT_LIBRARY)
  handtrack_live_example(handtrack_live_freenect handtrack_live_freenect.cpp
    ${HANDTRACK_FREENECT_LIBRARY} ${HANDTRACK_FREENECT_INCLUDE_DIR})
  message(STATUS "handtrack: handtrack_live_freenect built (${HANDTRACK_FREENECT_LIBRARY})")
else()
  message(STATUS "handtrack: handtrack_live_freenect skipped: libfreenect not found "
    "(libfreenect.h: ${HANDTRACK_FREENECT_INCLUDE_DIR}; install libfreenect-dev)")
endif()
if(HANDTRACK_WITH_OPENNI2)
  handtrack_live_example(handtrack_live_openni2 handtrack_live_openni2.cpp handtrack::handtrack)
  message(STATUS "handtrack: handtrack_live_openni2 built (libhandtrack's OpenNI2Device)")
else()
  message(STATUS "handtrack: handtrack_live_openni2 skipped: libhandtrack built without OpenNI2 "
    "(install libopenni2-dev; HANDTRACK_WITH_OPENNI2)")
endif()
# --- end of live sensors ---
