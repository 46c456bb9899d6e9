if(HANDTRACK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)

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
    test_metrics.cpp
    test_observation_builder.cpp
    test_initializer.cpp
  )
  target_link_libraries(handtrack_tests PRIVATE handtrack::handtrack GTest::gtest GTest::gtest_main
    handtrack_warnings)
  gtest_discover_tests(handtrack_tests DISCOVERY_TIMEOUT 60)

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
  gtest_discover_tests(handtrack_conformance_tests DISCOVERY_TIMEOUT 60)
  # --- end of renderer conformance suite ---

  include(${PROJECT_SOURCE_DIR}/tests/package/PackageTest.cmake)
  if(TARGET handtrack_demo)
    # The README's main job on a few frames: it must run and write its outputs.
    add_test(NAME handtrack_demo_smoke
      COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:handtrack_demo>
        -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demo_smoke -P ${CMAKE_CURRENT_SOURCE_DIR}/DemoSmoke.cmake)
  endif()
  if(TARGET handtrack_reproduce)  # examples/ is processed first; its add_test would not register
    add_test(NAME handtrack_reproduce_smoke COMMAND $<TARGET_FILE:handtrack_reproduce> --experiment budget --particles 8 --generations 3 --repetitions 1 --frames 4 --no-plot --output ${CMAKE_CURRENT_BINARY_DIR}/reproduce_smoke)
  endif()
endif()

if(HANDTRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# --- frame sources ---
# The RGB-D readers and writers on small datasets the tests write into temporary folders.
if(HANDTRACK_BUILD_TESTS)
  add_executable(handtrack_io_tests test_io.cpp)
  target_link_libraries(handtrack_io_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main handtrack_warnings opencv_imgcodecs)
  gtest_discover_tests(handtrack_io_tests DISCOVERY_TIMEOUT 60)
endif()
