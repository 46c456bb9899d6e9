include(GenerateExportHeader)

add_library(handtrack
  model/hand_pose.cpp
  model/hand_description.cpp
  model/hand_model.cpp
  core/camera.cpp
  core/observation.cpp
  core/objective.cpp
  core/tracker.cpp
  core/pso_optimizer.cpp
  synth/sequence.cpp
  eval/metrics.cpp
  render/renderer.cpp
  render/prepare.cpp
  render/observation_layout.cpp
  render/reference/reference_renderer.cpp
  render/cpu/cpu_renderer.cpp
  render/cpu/thread_pool.cpp
  render/cpu/kernel_sse2.cpp
  render/cpu/kernel_avx2.cpp
  render/cpu/kernel_avx512.cpp
)

# The pixel kernels are compiled once per instruction set and chosen at run time, so the
# library itself runs on any x86-64 (no -march=native anywhere).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(render/cpu/kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(render/cpu/kernel_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512bw;-mavx512vl;-mavx2;-mfma")
else()
  message(FATAL_ERROR "libhandtrack's CPU renderer currently needs an x86-64 target, got ${CMAKE_SYSTEM_PROCESSOR}")
endif()
add_library(handtrack::handtrack ALIAS handtrack)

set_target_properties(handtrack PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME handtrack)

set(HANDTRACK_GENERATED_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
generate_export_header(handtrack
  BASE_NAME HANDTRACK
  EXPORT_FILE_NAME ${HANDTRACK_GENERATED_INCLUDE_DIR}/handtrack/export.hpp)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
  ${HANDTRACK_GENERATED_INCLUDE_DIR}/handtrack/version.hpp @ONLY)

if(NOT BUILD_SHARED_LIBS)
  target_compile_definitions(handtrack PUBLIC HANDTRACK_STATIC_DEFINE)
endif()

target_include_directories(handtrack
  PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${HANDTRACK_GENERATED_INCLUDE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR})

target_compile_features(handtrack PUBLIC cxx_std_17)
# No floating-point contraction: the SIMD kernels and the scalar reference backend must round
# the same operations the same way (and results must not change with the compiler's mood).
target_compile_options(handtrack PRIVATE -ffp-contract=off)
target_link_libraries(handtrack
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> Threads::Threads $<BUILD_INTERFACE:handtrack_warnings>)
