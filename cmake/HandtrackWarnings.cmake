# Warning and sanitizer flags shared by every target of the project.
add_library(handtrack_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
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
elseif(MSVC)
  target_compile_options(handtrack_warnings INTERFACE /W4 /permissive-)
endif()

# The libFuzzer instrumentation (HANDTRACK_FUZZ), which adds its flags to handtrack_warnings.
include(HandtrackFuzz)
