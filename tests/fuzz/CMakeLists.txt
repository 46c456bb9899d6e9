# Fuzz targets (docs/reliability_fuzz.md): one fuzz_<name>.cpp per parser of outside input, each
# defining LLVMFuzzerTestOneInput.
#  - Every build links each with replay_main.cpp into fuzz_<name>_replay, and ctest runs
#    fuzz.replay.<name> over its seed corpus (corpus/<name>/) and the inputs of the crashes and
#    hangs found and fixed (regressions/<name>/), so those replay in the ordinary suite and, in a
#    HANDTRACK_SANITIZE or HANDTRACK_FUZZ build, under the sanitizers.
#  - HANDTRACK_FUZZ=ON (clang) also links each with libFuzzer into fuzz_<name>; run.sh runs them.
set(HANDTRACK_FUZZ_TARGETS
  intrinsics_json
  intrinsics_open3d
  hand_description_json
  pose_json
  skin_model_json
  tum_index
  frames_txt
  nyu_depth
  depth_png
  depth_tiff
  oni
  observation_builder
)

# The replay driver, compiled once for all targets.
add_library(fuzz_replay_main OBJECT replay_main.cpp)
target_link_libraries(fuzz_replay_main PRIVATE handtrack_warnings)

foreach(name ${HANDTRACK_FUZZ_TARGETS})
  # Compiled once: the same objects make the replay driver and, with HANDTRACK_FUZZ, the fuzzer
  # (every target of such a build already carries the coverage instrumentation,
  # -fsanitize=fuzzer-no-link; -fsanitize=fuzzer at link time adds libFuzzer's main).
  add_library(fuzz_${name}_objects OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  # The internal io::detail parsers (src/) are reached where no public call reaches them alone;
  # examples/ holds the pose-file reader of handtrack_track.
  target_include_directories(fuzz_${name}_objects PRIVATE ${PROJECT_SOURCE_DIR}/src
    ${PROJECT_SOURCE_DIR}/examples)
  target_link_libraries(fuzz_${name}_objects PRIVATE handtrack::handtrack
    nlohmann_json::nlohmann_json handtrack_warnings)
  if(HANDTRACK_WITH_OPENNI2)
    target_compile_definitions(fuzz_${name}_objects PRIVATE HANDTRACK_HAVE_OPENNI2)
  endif()
  # fuzz_<name>_replay: LLVMFuzzerTestOneInput on every file of the folders given.
  add_executable(fuzz_${name}_replay $<TARGET_OBJECTS:fuzz_${name}_objects>
    $<TARGET_OBJECTS:fuzz_replay_main>)
  set(fuzz_exes fuzz_${name}_replay)
  if(HANDTRACK_FUZZ)
    add_executable(fuzz_${name} $<TARGET_OBJECTS:fuzz_${name}_objects>)
    target_link_options(fuzz_${name} PRIVATE ${HANDTRACK_FUZZER_FLAGS})
    list(APPEND fuzz_exes fuzz_${name})
  endif()
  foreach(exe ${fuzz_exes})
    target_link_libraries(${exe} PRIVATE handtrack::handtrack nlohmann_json::nlohmann_json
      handtrack_warnings)
  endforeach()

  # The seeds must be there; regressions/<name>/ is read when it exists (checked when the test
  # runs, so a new folder of regression inputs needs no re-configure).
  add_test(NAME fuzz.replay.${name} COMMAND fuzz_${name}_replay
    ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} --optional ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set_tests_properties(fuzz.replay.${name} PROPERTIES TIMEOUT 120 LABELS fuzz)
endforeach()
# OpenNI2 dlopen()s its drivers, whose own leaks LeakSanitizer reports (see tests/CMakeLists.txt).
if(HANDTRACK_DRIVER_TEST_ENV)
  set_tests_properties(fuzz.replay.oni PROPERTIES ${HANDTRACK_DRIVER_TEST_ENV})
elseif(HANDTRACK_FUZZ)
  set_tests_properties(fuzz.replay.oni PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
# One at a time: OpenNI2's file player runs its own thread, which races with the streams being
# stopped and the device closed after an input it never delivers a frame for
# (regressions/oni/frame_never_delivered.oni); on a loaded machine that crashed once inside
# OpenNI2 (once in 8 runs of the suite at -j2 this session; never in 110 runs of it alone or
# two at a time).
set_tests_properties(fuzz.replay.oni PROPERTIES RUN_SERIAL TRUE)

# Writes the binary and generated seeds of corpus/ (not built by default; see make_seeds.cpp).
add_executable(fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(fuzz_make_seeds PRIVATE handtrack::handtrack nlohmann_json::nlohmann_json
  opencv_imgcodecs)
