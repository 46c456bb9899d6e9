find_package(benchmark REQUIRED)

add_executable(handtrack_bench_model bench_model.cpp)
target_link_libraries(handtrack_bench_model PRIVATE handtrack::handtrack benchmark::benchmark
  benchmark::benchmark_main handtrack_warnings)
