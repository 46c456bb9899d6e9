find_package(benchmark REQUIRED)

add_executable(handtrack_bench_model bench_model.cpp)
target_link_libraries(handtrack_bench_model PRIVATE handtrack::handtrack benchmark::benchmark
  benchmark::benchmark_main handtrack_warnings)

find_package(CLI11 REQUIRED)
add_executable(handtrack_bench handtrack_bench.cpp)
target_link_libraries(handtrack_bench PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json handtrack_warnings)

# The observation stage (skin detection, blob, dilation, depth window) on 640 x 480 frames.
add_executable(handtrack_bench_observation bench_observation.cpp)
target_link_libraries(handtrack_bench_observation PRIVATE handtrack::handtrack
  benchmark::benchmark benchmark::benchmark_main handtrack_warnings)
