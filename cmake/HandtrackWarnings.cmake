# Warning and sanitizer flags shared by every target of the project.
#
# HANDTRACK_GNU_COMPATIBLE_COMPILER: GCC or Clang (AppleClang too) with the GNU command line, i.e.
# not clang-cl. Every GNU-style flag of the project (these, -ffp-contract=off and the kernels' -m
# flags in src/CMakeLists.txt) is given under this test only.
if(CMAKE_CXX_COMPILER_ID MATCHES "^(GNU|Clang|AppleClang)$"
    AND NOT CMAKE_CXX_COMPILER_FRONTEND_VARIANT STREQUAL "MSVC")
  set(HANDTRACK_GNU_COMPATIBLE_COMPILER ON)
else()
  set(HANDTRACK_GNU_COMPATIBLE_COMPILER OFF)
endif()

add_library(handtrack_warnings INTERFACE)
if(HANDTRACK_GNU_COMPATIBLE_COMPILER)
  target_compile_options(handtrack_warnings INTERFACE
    -Wall -Wextra -Wpedantic -Wnon-virtual-dtor -Wshadow -Wconversion -Wno-sign-conversion
    -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2)
  if(HANDTRACK_WERROR)
    target_compile_options(handtrack_warnings INTERFACE -Werror)
  endif()
  if(HANDTRACK_SANITIZE)
    target_compile_options(handtrack_warnings INTERFACE
      -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(handtrack_warnings INTERFACE -fsanitize=address,undefined)
  endif()
  if(HANDTRACK_TSAN)
    if(HANDTRACK_SANITIZE)
      message(FATAL_ERROR "HANDTRACK_TSAN and HANDTRACK_SANITIZE cannot be combined (ThreadSanitizer "
                          "and AddressSanitizer exclude each other): configure two build folders")
    endif()
    target_compile_options(handtrack_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(handtrack_warnings INTERFACE -fsanitize=thread)
  endif()
else()
  if(HANDTRACK_SANITIZE OR HANDTRACK_TSAN)
    message(FATAL_ERROR "HANDTRACK_SANITIZE and HANDTRACK_TSAN give GCC/Clang flags "
      "(-fsanitize=...), which the ${CMAKE_CXX_COMPILER_ID} compiler (${CMAKE_CXX_COMPILER}) does "
      "not take: configure with GCC or Clang, or leave both OFF")
  endif()
  if(MSVC)
    target_compile_options(handtrack_warnings INTERFACE /W4 /permissive-)
    if(HANDTRACK_WERROR)
      target_compile_options(handtrack_warnings INTERFACE /WX)
    endif()
  endif()
endif()

# The libFuzzer instrumentation (HANDTRACK_FUZZ), which adds its flags to handtrack_warnings.
include(HandtrackFuzz)
