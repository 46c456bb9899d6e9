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
  )
  target_link_libraries(handtrack_tests PRIVATE handtrack::handtrack GTest::gtest GTest::gtest_main
    handtrack_warnings)
  gtest_discover_tests(handtrack_tests DISCOVERY_TIMEOUT 60)

  # Replaces the global operator new to count allocations, hence its own executable.
  add_executable(handtrack_allocation_tests test_allocations.cpp)
  target_link_libraries(handtrack_allocation_tests PRIVATE handtrack::handtrack GTest::gtest
    GTest::gtest_main handtrack_warnings)
  gtest_discover_tests(handtrack_allocation_tests DISCOVERY_TIMEOUT 60)

  include(${PROJECT_SOURCE_DIR}/tests/package/PackageTest.cmake)
endif()

if(HANDTRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
