if(HANDTRACK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # Mesa's GL driver and OpenNI2's device drivers are dlopen()ed and leak a little on their own
  # (LeakSanitizer cannot even name them once unloaded): sanitizer builds run the tests that
  # load them without leak checking, everything else with it. Appended to the caller's
  # ASAN_OPTIONS (tests/reliability/ci.sh's halt_on_error, ...), which stay in force.
  # fakenect's libfreenect (the replay driver, LD_PRELOADed by the fakenect script) also calls
  # strchr() on a frame buffer it read without a terminating NUL: ASan reports that inside the
  # driver (interceptor `index` called from libfreenect.so), so the fakenect tests run with
  # tests/reliability/asan.supp, which names that library's interceptor calls and nothing else.
  set(HANDTRACK_DRIVER_TEST_ENV "")
  set(HANDTRACK_FAKENECT_TEST_ENV "")
  if(HANDTRACK_SANITIZE)
    set(HANDTRACK_DRIVER_TEST_ENV ENVIRONMENT_MODIFICATION
      "ASAN_OPTIONS=string_append::detect_leaks=0")
    set(HANDTRACK_FAKENECT_TEST_ENV ENVIRONMENT_MODIFICATION
      "ASAN_OPTIONS=string_append::detect_leaks=0:suppressions=${PROJECT_SOURCE_DIR}/tests/reliability/asan.supp")
  endif()

  add_executable(handtrack_tests
    test_hand_pose.cpp
    test_hand_model.cpp
    test_hand_description.cpp
    test_renderer.cpp
    test_observation.cpp
    test_objective.cpp
    test_tracker.cpp
    test_pso.cpp
    test_synth.cpp
    test_scene.cpp
    test_metrics.cpp
    test_observation_builder.cpp
    test_skin_detector.cpp
    test_initializer.cpp
    test_overlay.cpp
    test_shape_calibrator.cpp
    test_online_calibration.cpp
  )
  target_link_libraries(handtrack_tests PRIVATE handtrack::handtrack GTest::gtest GTest::gtest_main
    handtrack_warnings)
  gtest_discover_tests(handtrack_tests DISCOVERY_TIMEOUT 60)

  # ThreadSanitizer builds (HANDTRACK_TSAN, tests/reliability/ci.sh) build only the tests that
  # start threads, in one executable: the tracker's (two trackers in two threads among them), the
  # renderer's with its worker pool, the overlay's per-thread buffers, the online calibration's
  # background thread; with the conformance suite (thread bindings) and the allocation tests (1
  # and 2 render threads) below.
  if(HANDTRACK_TSAN)
    add_executable(handtrack_tsan_tests test_tracker.cpp test_renderer.cpp test_overlay.cpp
      test_online_calibration.cpp)
    target_link_libraries(handtrack_tsan_tests PRIVATE handtrack::handtrack GTest::gtest
      GTest::gtest_main handtrack_warnings)
    gtest_discover_tests(handtrack_tsan_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX tsan.)
  endif()

  # The picture of a full synthetic scene in docs/scenes.md, and the time per scene frame.
  add_executable(make_scene_picture make_scene_picture.cpp)
  target_link_libraries(make_scene_picture PRIVATE handtrack::handtrack opencv_imgcodecs
    handtrack_warnings)

  # Replaces the global operator new to count allocations, hence its own executable.
  add_executable(handtrack_allocation_tests test_allocations.cpp)
  target_link_libraries(handtrack_allocation_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main handtrack_warnings)
  gtest_discover_tests(handtrack_allocation_tests DISCOVERY_TIMEOUT 60)

  # --- renderer conformance suite ---
  # One suite, parameterised over every backend built (cpu, reference, and gl when
  # HANDTRACK_WITH_GL), in its own executable so CI can run it alone (on llvmpipe without a GPU).
  add_executable(handtrack_conformance_tests test_renderer_conformance.cpp)
  target_link_libraries(handtrack_conformance_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main Threads::Threads handtrack_warnings)
  gtest_discover_tests(handtrack_conformance_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ${HANDTRACK_DRIVER_TEST_ENV})
  # --- end of renderer conformance suite ---

  # The GL backend's shaders through Khronos' reference front end, which is stricter than Mesa
  # (and closer to what NVIDIA's compiler rejects): each must compile as desktop GLSL 4.30.
  # glslang-tools comes with cmake/install-deps.sh.
  if(HANDTRACK_WITH_GL)
    find_program(HANDTRACK_GLSLANG glslangValidator)
    if(HANDTRACK_GLSLANG)
      file(GLOB _handtrack_shaders ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
      foreach(shader ${_handtrack_shaders})
        get_filename_component(name ${shader} NAME)
        string(REGEX REPLACE "^.*\\.(vert|frag|comp)\\.glsl$" "\\1" stage ${name})
        add_test(NAME shader.${name} COMMAND ${HANDTRACK_GLSLANG} -S ${stage} ${shader})
      endforeach()
    else()
      message(WARNING "glslangValidator not found: the shader validation tests are not built "
                      "(apt-get install glslang-tools, or cmake/install-deps.sh)")
    endif()
  endif()

  # The include graph follows the layers (docs/architecture.md, "Layers"); the detects_* tests
  # run the same script on the broken trees of include_layers/ and expect it to fail, naming the
  # file, the line and the layers.
  add_test(NAME include_layers
    COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/IncludeLayers.cmake)
  foreach(case
      "an_upward_include;upward;src/core/value.hpp:6: includes .track/loop.hpp., from layer core .rank 0. to layer track .rank 6.: an include must not point up"
      "an_unplaced_file;unplaced;src/gadgets/gadget.cpp: not placed by the layer table"
      "a_backend_include_in_the_shared_render_part;backend;src/render/shared.hpp:6: includes .render/cpu/kernel.hpp., from layer render .rank 2. to layer render/cpu .rank 3.: the shared render part must not include a backend's private header")
    list(GET case 0 name)
    list(GET case 1 tree)
    list(GET case 2 message)
    add_test(NAME include_layers.detects_${name} COMMAND ${CMAKE_COMMAND}
      "-DCOMMAND=${CMAKE_COMMAND};-DROOT=${CMAKE_CURRENT_SOURCE_DIR}/include_layers/${tree};-P;${CMAKE_CURRENT_SOURCE_DIR}/IncludeLayers.cmake"
      -DEXIT_CODE=1 "-DMESSAGE=${message}" -DLINES=any -P ${CMAKE_CURRENT_SOURCE_DIR}/ExpectFailure.cmake)
  endforeach()

  include(${PROJECT_SOURCE_DIR}/tests/package/PackageTest.cmake)
  if(TARGET handtrack_demo)
    # The README's main job on a few frames: it must run and write its outputs.
    add_test(NAME handtrack_demo_smoke
      COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:handtrack_demo>
        -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demo_smoke -P ${CMAKE_CURRENT_SOURCE_DIR}/DemoSmoke.cmake)
  endif()
  if(TARGET handtrack_reproduce)  # examples/ is processed first; its add_test would not register
    add_test(NAME handtrack_reproduce_smoke COMMAND $<TARGET_FILE:handtrack_reproduce> --experiment budget --particles 8 --generations 3 --repetitions 1 --frames 4 --no-plot --output ${CMAKE_CURRENT_BINARY_DIR}/reproduce_smoke)
    # The plot, drawn in-process (examples/plot.hpp): one run leaves DIR/budget.png, no Python.
    add_test(NAME handtrack_reproduce_plot_smoke COMMAND $<TARGET_FILE:handtrack_reproduce> --experiment budget --particles 8 --generations 2,3 --repetitions 1 --frames 2 --threads 2 --output ${CMAKE_CURRENT_BINARY_DIR}/reproduce_plot_smoke)
    set_tests_properties(handtrack_reproduce_plot_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"plot\":\"[^\"]*reproduce_plot_smoke/budget[.]png\"")
    # The shape experiment (docs/calibration.md) on two hands, 24 frames, 8 of them calibrated on,
    # one calibration pass (--passes 1; the scene smoke below runs the default two).
    add_test(NAME handtrack_reproduce_shape_smoke COMMAND $<TARGET_FILE:handtrack_reproduce> --experiment shape --scales 0.9 --variants 1 --frames 24 --calibration-frames 8 --tracking-runs 1 --passes 1 --threads 2 --no-plot --output ${CMAKE_CURRENT_BINARY_DIR}/reproduce_shape_smoke)
    set_tests_properties(handtrack_reproduce_shape_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"experiment\":\"shape\".*\"variant1\".*\"passes\":1")
    # The same on the realistic scene (every element of the scene experiment): one more case per
    # hand, its frames through ObservationBuilder.
    add_test(NAME handtrack_reproduce_shape_scene_smoke COMMAND $<TARGET_FILE:handtrack_reproduce> --experiment shape --scales 0.9 --variants 0 --frames 24 --calibration-frames 8 --tracking-runs 1 --scene all --threads 2 --no-plot --output ${CMAKE_CURRENT_BINARY_DIR}/reproduce_shape_scene_smoke)
    set_tests_properties(handtrack_reproduce_shape_scene_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"experiment\":\"shape\".*\"scale0.9[+]all\":[{]\"scene\":\"all\".*\"scene\":\"all\"")
  endif()
  if(TARGET handtrack_reproduce)
    # The realistic-scene experiment (docs/scenes.md) on a few frames with a tiny budget.
    add_test(NAME handtrack_reproduce_scene_smoke COMMAND $<TARGET_FILE:handtrack_reproduce>
      --experiment scene --rows hand_only,kinect_depth,all,all_skin --distances 500,1000
      --particles 8 --generations 3 --frames 3 --no-plot
      --output ${CMAKE_CURRENT_BINARY_DIR}/reproduce_scene_smoke)
    set_tests_properties(handtrack_reproduce_scene_smoke PROPERTIES
      PASS_REGULAR_EXPRESSION "\"experiment\":\"scene\",\"median_delta_mm\".*\"skin\":{\"all\"")
  endif()
endif()

if(HANDTRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Real sensor frames (../shared/realdata beside the clone) for the tests that use them when there.
set(HANDTRACK_REALDATA_DIR "${PROJECT_SOURCE_DIR}/../shared/realdata" CACHE PATH
  "Folder of real sensor frames for the real-data tests (../shared/realdata)")
mark_as_advanced(HANDTRACK_REALDATA_DIR)

# --- frame sources ---
# The RGB-D readers and writers on small datasets the tests write into temporary folders.
if(HANDTRACK_BUILD_TESTS)
  # test_result_writer.cpp: what ResultWriter writes and its errors.
  add_executable(handtrack_io_tests test_io.cpp test_result_writer.cpp)
  target_link_libraries(handtrack_io_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main nlohmann_json::nlohmann_json handtrack_warnings opencv_imgcodecs)
  # The real depth-only frames of ../shared/realdata read with their intrinsics (skipped without).
  target_compile_definitions(handtrack_io_tests PRIVATE
    HANDTRACK_REALDATA_DIR="${HANDTRACK_REALDATA_DIR}"
    HANDTRACK_SR305_INTRINSICS="${PROJECT_SOURCE_DIR}/examples/data/sr305_intrinsics.json")
  gtest_discover_tests(handtrack_io_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ${HANDTRACK_DRIVER_TEST_ENV})
endif()

# Every registered reader through the same checks, one at a time (RUN_SERIAL): OpenNI2's file
# player thread races with the device being closed after a depth-only recording is read to its
# end (a SEGV inside libOniFile in about 1 of 20 runs with four copies at once on 2 cores, none in
# 60 alone; docs/reliability.md). The same for the .oni tests below.
if(HANDTRACK_BUILD_TESTS)
  add_executable(handtrack_reader_tests test_reader_conformance.cpp)
  target_link_libraries(handtrack_reader_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main handtrack_warnings opencv_imgcodecs)
  gtest_discover_tests(handtrack_reader_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ${HANDTRACK_DRIVER_TEST_ENV} RUN_SERIAL TRUE)
endif()

# --- example programs ---
# handtrack_track and handtrack_segment end to end on a recording the test writes.
if(HANDTRACK_BUILD_TESTS AND TARGET handtrack_track AND TARGET handtrack_segment
   AND TARGET handtrack_calibrate)
  add_executable(handtrack_example_tests test_examples.cpp)
  target_link_libraries(handtrack_example_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main nlohmann_json::nlohmann_json handtrack_warnings)
  target_compile_definitions(handtrack_example_tests PRIVATE
    HANDTRACK_TRACK_EXE="$<TARGET_FILE:handtrack_track>"
    HANDTRACK_SEGMENT_EXE="$<TARGET_FILE:handtrack_segment>"
    HANDTRACK_CALIBRATE_EXE="$<TARGET_FILE:handtrack_calibrate>")
  add_dependencies(handtrack_example_tests handtrack_track handtrack_segment handtrack_calibrate)
  if(TARGET handtrack_demo)  # the kill test of a recording (--save-frames)
    target_compile_definitions(handtrack_example_tests PRIVATE
      HANDTRACK_DEMO_EXE="$<TARGET_FILE:handtrack_demo>")
    add_dependencies(handtrack_example_tests handtrack_demo)
  endif()
  if(TARGET handtrack_live_openni2)  # its stream-fault test (a damaged .oni as the device)
    target_compile_definitions(handtrack_example_tests PRIVATE
      HANDTRACK_LIVE_OPENNI2_EXE="$<TARGET_FILE:handtrack_live_openni2>")
    add_dependencies(handtrack_example_tests handtrack_live_openni2)
  endif()
  # The programs open .oni recordings through OpenNI2, whose drivers leak (see above).
  # Each test writes in its own folder (named after the process), so they run in parallel.
  gtest_discover_tests(handtrack_example_tests DISCOVERY_TIMEOUT 60 PROPERTIES
    ${HANDTRACK_DRIVER_TEST_ENV})
endif()
# handtrack_track on the real depth-only frames of ../shared/realdata (a RealSense SR305, numbered
# 16-bit PNGs) with examples/data/sr305_intrinsics.json; skipped (exit 77) without the folder.
if(HANDTRACK_BUILD_TESTS AND TARGET handtrack_track)
  set(_handtrack_sr305 "${HANDTRACK_REALDATA_DIR}/sr305-20210326-231615")
  add_test(NAME handtrack_track.realdata_sr305
    COMMAND sh -c "[ -d \"$0\" ] || { echo \"SKIPPED: $0 does not exist\"; exit 77; }; exec \"$@\""
      "${_handtrack_sr305}" ${CMAKE_COMMAND} -DTRACK=$<TARGET_FILE:handtrack_track>
      "-DDATA=${_handtrack_sr305}" "-DINTRINSICS=${PROJECT_SOURCE_DIR}/examples/data/sr305_intrinsics.json"
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/realdata_sr305 -P ${CMAKE_CURRENT_SOURCE_DIR}/RealDataTrack.cmake)
  set_tests_properties(handtrack_track.realdata_sr305 PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
# Every example answers --help; the live programs without a sensor say so in one line (exit 1).
if(HANDTRACK_BUILD_TESTS)
  foreach(example handtrack_demo handtrack_reproduce handtrack_track handtrack_segment
                  handtrack_live_freenect handtrack_live_openni2)
    if(TARGET ${example})
      add_test(NAME ${example}.help COMMAND ${example} --help)
      set_tests_properties(${example}.help PROPERTIES PASS_REGULAR_EXPRESSION "Usage:")
    endif()
  endforeach()
  if(TARGET handtrack_live_openni2)
    add_test(NAME handtrack_live_openni2.no_device COMMAND ${CMAKE_COMMAND}
      "-DCOMMAND=$<TARGET_FILE:handtrack_live_openni2>;--list" -DEXIT_CODE=1
      "-DMESSAGE=handtrack_live_openni2: no OpenNI2 device found"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/ExpectFailure.cmake)
    # OpenNI2 dlopen()s its device drivers, whose leaks LeakSanitizer reports (see above).
    if(HANDTRACK_DRIVER_TEST_ENV)
      set_tests_properties(handtrack_live_openni2.no_device PROPERTIES ${HANDTRACK_DRIVER_TEST_ENV})
    endif()
  endif()
  if(TARGET handtrack_live_freenect)
    add_test(NAME handtrack_live_freenect.no_device COMMAND ${CMAKE_COMMAND}
      "-DCOMMAND=$<TARGET_FILE:handtrack_live_freenect>;--list" -DEXIT_CODE=1
      "-DMESSAGE=handtrack_live_freenect: no Kinect found"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/ExpectFailure.cmake)
  endif()
  # --depth-only with skin segmentation (which needs colour) is a bad command line.
  foreach(live handtrack_live_freenect handtrack_live_openni2)
    if(TARGET ${live})
      add_test(NAME ${live}.depth_only_skin COMMAND ${CMAKE_COMMAND}
        "-DCOMMAND=$<TARGET_FILE:${live}>;--depth-only;--segmentation;skin" -DEXIT_CODE=2
        "-DMESSAGE=${live}: --segmentation: skin needs colour"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/ExpectFailure.cmake)
    endif()
  endforeach()
endif()

# --- live sensors ---
# handtrack_live_freenect under libfreenect's own replay (fakenect, from libfreenect-bin) on a
# recording that make_fakenect_recording writes in fakenect's format from the synthetic
# sequence. Skipped, with the reason, when fakenect or the program is missing.
# One at a time (RUN_SERIAL): fakenect replays at the recording's own pace, as a sensor would, so
# a program slowed by tests beside it (under the sanitizers: 0.5 frames/s) misses frames and the
# expected tracking states no longer hold.
if(HANDTRACK_BUILD_TESTS)
  find_program(HANDTRACK_FAKENECT fakenect)
  mark_as_advanced(HANDTRACK_FAKENECT)
  if(TARGET handtrack_live_freenect)
    add_executable(make_fakenect_recording make_fakenect_recording.cpp)
    target_link_libraries(make_fakenect_recording PRIVATE handtrack::handtrack handtrack_warnings)
    add_test(NAME handtrack_live_freenect_fakenect
      COMMAND ${CMAKE_COMMAND} -DFAKENECT=${HANDTRACK_FAKENECT}
        -DPROGRAM=$<TARGET_FILE:handtrack_live_freenect>
        -DMAKE_RECORDING=$<TARGET_FILE:make_fakenect_recording>
        -DOUT=${CMAKE_CURRENT_BINARY_DIR}/live_freenect -P ${CMAKE_CURRENT_SOURCE_DIR}/LiveFreenectTest.cmake)
  else()
    add_test(NAME handtrack_live_freenect_fakenect COMMAND ${CMAKE_COMMAND} -E echo
      "SKIPPED: handtrack_live_freenect was not built (libfreenect-dev not found)")
  endif()
  set_tests_properties(handtrack_live_freenect_fakenect PROPERTIES
    SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 120 RUN_SERIAL TRUE
    ${HANDTRACK_FAKENECT_TEST_ENV})
  # The same with --depth-only: no video stream, a depth-only --record folder.
  if(TARGET handtrack_live_freenect)
    add_test(NAME handtrack_live_freenect_fakenect_depth_only
      COMMAND ${CMAKE_COMMAND} -DFAKENECT=${HANDTRACK_FAKENECT}
        -DPROGRAM=$<TARGET_FILE:handtrack_live_freenect>
        -DMAKE_RECORDING=$<TARGET_FILE:make_fakenect_recording> -DDEPTH_ONLY=ON
        -DOUT=${CMAKE_CURRENT_BINARY_DIR}/live_freenect_depth_only
        -P ${CMAKE_CURRENT_SOURCE_DIR}/LiveFreenectTest.cmake)
    set_tests_properties(handtrack_live_freenect_fakenect_depth_only PROPERTIES
      SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 120 RUN_SERIAL TRUE
    ${HANDTRACK_FAKENECT_TEST_ENV})
    # The recording ends mid-run (fakenect running out, a Kinect unplugged): a clean end.
    add_test(NAME handtrack_live_freenect_fakenect_ends
      COMMAND ${CMAKE_COMMAND} -DFAKENECT=${HANDTRACK_FAKENECT}
        -DPROGRAM=$<TARGET_FILE:handtrack_live_freenect>
        -DMAKE_RECORDING=$<TARGET_FILE:make_fakenect_recording>
        -DOUT=${CMAKE_CURRENT_BINARY_DIR}/live_freenect_ends
        -P ${CMAKE_CURRENT_SOURCE_DIR}/LiveFreenectEndsTest.cmake)
    set_tests_properties(handtrack_live_freenect_fakenect_ends PROPERTIES
      SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 240 RUN_SERIAL TRUE
      ${HANDTRACK_FAKENECT_TEST_ENV})
  endif()
endif()
# --- end of live sensors ---

# --- OpenNI2 recording ---
# The .oni reader through OpenNI2's own file player, on a recording make_oni_recording.hpp writes
# (skipped when libhandtrack is built without OpenNI2).
if(HANDTRACK_BUILD_TESTS)
  add_executable(handtrack_oni_tests test_io_oni.cpp)
  target_link_libraries(handtrack_oni_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main handtrack_warnings opencv_imgcodecs)
  if(HANDTRACK_WITH_OPENNI2)
    target_compile_definitions(handtrack_oni_tests PRIVATE HANDTRACK_HAVE_OPENNI2)
  endif()
  gtest_discover_tests(handtrack_oni_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ${HANDTRACK_DRIVER_TEST_ENV} RUN_SERIAL TRUE)
endif()
# --- end of OpenNI2 recording ---

# --- fuzzing ---
# The fuzz targets' replay drivers (every build) and the libFuzzer binaries (HANDTRACK_FUZZ).
if(HANDTRACK_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()
