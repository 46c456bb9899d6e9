# libFuzzer builds (tests/fuzz/, docs/reliability_fuzz.md). HANDTRACK_FUZZ=ON instruments every
# target of the project for coverage-guided fuzzing with AddressSanitizer and
# UndefinedBehaviorSanitizer (-fsanitize=fuzzer-no-link,address,undefined on the library, the
# tests and the replay drivers); tests/fuzz/ then also links each fuzz target with libFuzzer's
# main (-fsanitize=fuzzer) as fuzz_<name>. libFuzzer ships with clang only.
option(HANDTRACK_FUZZ "Build the libFuzzer targets (clang only) and instrument everything for them"
  OFF)
if(HANDTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HANDTRACK_FUZZ=ON needs clang (libFuzzer ships with it), but the C++ "
      "compiler is ${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}); configure a fresh build "
      "folder with -DCMAKE_CXX_COMPILER=clang++ (Debian: apt-get install clang "
      "libclang-rt-dev), or leave HANDTRACK_FUZZ OFF")
  endif()
  # With HANDTRACK_SANITIZE (tests/reliability/ci.sh builds so: one build for the sanitized suite
  # and the fuzzers) that option brings the sanitizers and their test settings; alone, this does.
  target_compile_options(handtrack_warnings INTERFACE -fsanitize=fuzzer-no-link)
  if(NOT HANDTRACK_SANITIZE)
    target_compile_options(handtrack_warnings INTERFACE
      -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_link_options(handtrack_warnings INTERFACE -fsanitize=address,undefined)
  endif()
  # The flags a fuzz target itself is compiled and linked with (tests/fuzz/CMakeLists.txt).
  set(HANDTRACK_FUZZER_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)
endif()
