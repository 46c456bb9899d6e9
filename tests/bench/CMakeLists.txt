find_package(benchmark REQUIRED)

add_executable(handtrack_bench_model bench_model.cpp)
target_link_libraries(handtrack_bench_model PRIVATE handtrack::handtrack benchmark::benchmark
  benchmark::benchmark_main handtrack_warnings)

find_package(CLI11 REQUIRED)
# allocation_counter.cpp replaces operator new and the malloc family (for --mode soak): only
# this program links it.
add_executable(handtrack_bench handtrack_bench.cpp soak.cpp allocation_counter.cpp)
target_link_libraries(handtrack_bench PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json handtrack_warnings)

# The soak's scenario on 700 frames (an occlusion burst, an exit and a return, seven corrupt
# frames): passes only when the program's own checks pass (every frame accounted for, corrupt
# frames rejected, no allocation in a steady-state frame, resident memory flat).
if(HANDTRACK_BUILD_TESTS)
  add_test(NAME handtrack_bench.soak_short
    COMMAND handtrack_bench --mode soak --frames 700 --report-every 100)
  set_tests_properties(handtrack_bench.soak_short PROPERTIES TIMEOUT 120)
endif()

# The observation stage (skin detection, blob, dilation, depth window) on 640 x 480 frames.
add_executable(handtrack_bench_observation bench_observation.cpp)
target_link_libraries(handtrack_bench_observation PRIVATE handtrack::handtrack
  benchmark::benchmark benchmark::benchmark_main handtrack_warnings)

# ShapeCalibrator on 30 frames (issue 14's bound: <= 10 s on the 2-core machine).
add_executable(handtrack_bench_calibration bench_calibration.cpp)
target_link_libraries(handtrack_bench_calibration PRIVATE handtrack::handtrack
  benchmark::benchmark benchmark::benchmark_main handtrack_warnings)

# gpu-check.sh itself, so it cannot rot between the rare runs on a GPU: the whole script on
# llvmpipe (--allow-software, two frames per variant) with a kit made of this build's binaries,
# through the paths the lent NVIDIA machines take (the kit's libEGL, a vendor file under the
# driver's folder: a fake one that names Mesa's vendor library).
if(HANDTRACK_BUILD_TESTS AND HANDTRACK_WITH_GL AND TARGET handtrack_conformance_tests)
  add_test(NAME gpu_check_script
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:handtrack_bench>
      -DCONFORMANCE=$<TARGET_FILE:handtrack_conformance_tests>
      -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/gpu-check.sh
      -DKIT=${CMAKE_CURRENT_BINARY_DIR}/gpu-check-kit
      -DEGL_LIBRARY=${OPENGL_egl_LIBRARY}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/GpuCheckSelfTest.cmake)
  set_tests_properties(gpu_check_script PROPERTIES TIMEOUT 300 ${HANDTRACK_DRIVER_TEST_ENV})
endif()
