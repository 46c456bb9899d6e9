include(GenerateExportHeader)

add_library(handtrack
  model/hand_pose.cpp
  model/hand_description.cpp
  model/hand_model.cpp
  core/errors.cpp
  core/version.cpp
  core/camera.cpp
  core/observation.cpp
  solve/objective.cpp
  track/tracker.cpp
  track/track_result.cpp
  solve/pso_optimizer.cpp
  track/pose_initializer.cpp
  track/shape_calibrator.cpp
  track/online_calibration.cpp
  viz/overlay.cpp
  io/result_writer.cpp
  synth/sequence.cpp
  synth/scene.cpp
  eval/metrics.cpp
  segment/skin_detector.cpp
  segment/observation_builder.cpp
  segment/skin_segmenter.cpp
  segment/surface_segmenter.cpp
  segment/depth_segmentation.cpp
  segment/wrist_cut.cpp
  render/renderer.cpp
  render/factory/renderer_factory.cpp
  render/factory/backend_registry.cpp
  render/prepare.cpp
  render/observation_layout.cpp
  render/reference/reference_renderer.cpp
  render/cpu/cpu_renderer.cpp
  render/cpu/thread_pool.cpp
  render/cpu/kernel_portable.cpp
)
add_library(handtrack::handtrack ALIAS handtrack)

# The CPU renderer's pixel kernels (render/cpu/kernel_impl.inl) are written with GCC/Clang vector
# extensions (__attribute__((vector_size))) and given GNU-style flags.
if(NOT HANDTRACK_GNU_COMPATIBLE_COMPILER)
  message(FATAL_ERROR "libhandtrack builds with GCC or Clang (GNU command line) only: the CPU "
    "renderer's kernels (src/render/cpu/kernel_impl.inl) use GCC vector extensions, which the "
    "${CMAKE_CXX_COMPILER_ID} compiler ${CMAKE_CXX_COMPILER} (front end: "
    "'${CMAKE_CXX_COMPILER_FRONTEND_VARIANT}') does not offer")
endif()

# The pixel kernels are compiled once per instruction set and chosen at run time (cpu_isa), so
# the library itself runs on any CPU of its architecture (no -march=native anywhere). The
# portable kernel (render/cpu/kernel_portable.cpp: no intrinsics, no -m flags) is built on every
# architecture; x86-64 adds sse2, avx2 and avx512, which cpu_isa = auto prefers.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|x64)$")
  target_sources(handtrack PRIVATE
    render/cpu/kernel_sse2.cpp
    render/cpu/kernel_avx2.cpp
    render/cpu/kernel_avx512.cpp)
  set_source_files_properties(render/cpu/kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(render/cpu/kernel_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512bw;-mavx512vl;-mavx2;-mfma")
  target_compile_definitions(handtrack PRIVATE HANDTRACK_HAVE_X86_KERNELS)
  # Each kernel file defines HT_ISA and includes kernel_impl.inl: never two in one unity batch
  # (the sanitizer builds of tests/reliability/ci.sh use CMAKE_UNITY_BUILD).
  set_source_files_properties(render/cpu/kernel_sse2.cpp render/cpu/kernel_portable.cpp
    PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  message(STATUS "handtrack: CPU renderer kernels: avx512, avx2, sse2, portable")
else()
  message(STATUS "handtrack: CPU renderer kernels: portable only (no SIMD kernels for "
    "${CMAKE_SYSTEM_PROCESSOR}: the sse2/avx2/avx512 kernels are x86-64 only)")
endif()

# The default skin colour model is computed at build time from Jones & Rehg's published
# mixtures (src/segment/skin_model_generator.cpp; docs/observation.md).
add_executable(handtrack_skin_model_generator segment/skin_model_generator.cpp)
if(HANDTRACK_GNU_COMPATIBLE_COMPILER)
  target_compile_options(handtrack_skin_model_generator PRIVATE -O2)  # ~1 s, even in Debug builds
endif()
set(HANDTRACK_SKIN_MODEL_INC ${CMAKE_CURRENT_BINARY_DIR}/generated/default_skin_model.inc)
add_custom_command(OUTPUT ${HANDTRACK_SKIN_MODEL_INC}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND handtrack_skin_model_generator ${HANDTRACK_SKIN_MODEL_INC}
  DEPENDS handtrack_skin_model_generator
  COMMENT "Computing the default skin colour model")
target_sources(handtrack PRIVATE ${HANDTRACK_SKIN_MODEL_INC})
set_source_files_properties(segment/skin_detector.cpp PROPERTIES
  OBJECT_DEPENDS ${HANDTRACK_SKIN_MODEL_INC})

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
    ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/generated)

target_compile_features(handtrack PUBLIC cxx_std_17)
# No floating-point contraction: the SIMD kernels and the scalar reference backend must round
# the same operations the same way (and results must not change with the compiler's mood).
if(HANDTRACK_GNU_COMPATIBLE_COMPILER)
  target_compile_options(handtrack PRIVATE -ffp-contract=off)
endif()
target_link_libraries(handtrack
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> Threads::Threads $<BUILD_INTERFACE:handtrack_warnings>)

# --- GL backend ---
# The "gl" renderer (src/render/gl/, shaders/*.glsl): headless EGL + desktop OpenGL 4.3 core.
# It links libEGL only (GL entry points come from eglGetProcAddress) and needs the Khronos
# headers (EGL/egl.h, GL/glcorearb.h) and GLM at build time. Default ON when they are found.
find_package(OpenGL COMPONENTS EGL)
find_package(glm CONFIG QUIET)
find_path(HANDTRACK_GLCOREARB_INCLUDE_DIR GL/glcorearb.h HINTS ${OPENGL_INCLUDE_DIR})
if(TARGET OpenGL::EGL AND TARGET glm::glm AND HANDTRACK_GLCOREARB_INCLUDE_DIR)
  set(_handtrack_gl_found ON)
else()
  set(_handtrack_gl_found OFF)
endif()
option(HANDTRACK_WITH_GL "Build the GL (EGL + OpenGL 4.3) renderer backend" ${_handtrack_gl_found})
if(HANDTRACK_WITH_GL)
  if(NOT _handtrack_gl_found)
    message(FATAL_ERROR
      "HANDTRACK_WITH_GL is ON but its build dependencies were not all found: libEGL "
      "(OpenGL::EGL: ${OpenGL_EGL_FOUND}), GLM (glm::glm: ${glm_FOUND}), GL/glcorearb.h "
      "(${HANDTRACK_GLCOREARB_INCLUDE_DIR}). On Debian/Ubuntu: apt-get install libegl-dev "
      "libgl-dev libglm-dev (cmake/install-deps.sh), or configure with -DHANDTRACK_WITH_GL=OFF.")
  endif()
  include(HandtrackShaders)
  target_sources(handtrack PRIVATE
    render/gl/gl_api.cpp
    render/gl/egl_context.cpp
    render/gl/gl_objects.cpp
    render/gl/gl_renderer.cpp)
  handtrack_embed_shaders(handtrack
    NAMESPACE handtrack::gl::shaders
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/handtrack_shaders.cpp
    SHADERS
      ${PROJECT_SOURCE_DIR}/shaders/primitive.vert.glsl
      ${PROJECT_SOURCE_DIR}/shaders/primitive.frag.glsl
      ${PROJECT_SOURCE_DIR}/shaders/compare.comp.glsl
      ${PROJECT_SOURCE_DIR}/shaders/mesh.vert.glsl
      ${PROJECT_SOURCE_DIR}/shaders/mesh.frag.glsl)
  target_include_directories(handtrack SYSTEM PRIVATE ${HANDTRACK_GLCOREARB_INCLUDE_DIR})
  target_link_libraries(handtrack PRIVATE OpenGL::EGL $<BUILD_INTERFACE:glm::glm>)
  target_compile_definitions(handtrack PRIVATE HANDTRACK_HAVE_GL)
  message(STATUS "handtrack: GL renderer backend ON")
else()
  message(STATUS "handtrack: GL renderer backend OFF")
endif()

# --- frame sources ---
# RGB-D dataset readers and writers (include/handtrack/io/frame_source.hpp), one row each in the
# reader registry (io/readers.cpp). The OpenNI2 .oni reader and io::OpenNI2Device
# (io/openni2_device.hpp; without OpenNI2 it throws) are built when libopenni2-dev is found
# (HANDTRACK_WITH_OPENNI2, ON by default then); formatAvailable(FrameFormat::kOni) tells at run
# time.
target_sources(handtrack PRIVATE
  io/frame_source.cpp
  io/readers.cpp
  io/frame_writer.cpp
  io/file_reading.cpp
  io/frame_checks.cpp
  io/index_files.cpp
  io/intrinsics_json.cpp
  io/listed_source.cpp
  io/nyu_source.cpp
  io/openni2_device.cpp
  io/pairs_source.cpp
  io/png_check.cpp
  io/tum_source.cpp
)
# cmake/FindOpenNI2.cmake (OpenNI2::OpenNI2; pkg-config's libopenni2.pc gives hints). A static
# libhandtrack's package then find_dependency()s OpenNI2 through the same module
# (cmake/HandtrackInstall.cmake installs it beside handtrackConfig.cmake).
find_package(OpenNI2 QUIET)
option(HANDTRACK_WITH_OPENNI2 "Build the OpenNI2 .oni frame source and io::OpenNI2Device"
  ${OpenNI2_FOUND})
if(HANDTRACK_WITH_OPENNI2)
  if(NOT OpenNI2_FOUND)
    message(FATAL_ERROR "HANDTRACK_WITH_OPENNI2 is ON but OpenNI2 was not found (OpenNI.h: "
      "${OpenNI2_INCLUDE_DIR}, libOpenNI2: ${OpenNI2_LIBRARY}); install "
      "libopenni2-dev or configure with -DHANDTRACK_WITH_OPENNI2=OFF")
  endif()
  target_sources(handtrack PRIVATE io/oni_source.cpp)
  target_compile_definitions(handtrack PRIVATE HANDTRACK_HAVE_OPENNI2)
  # The imported target's include directory is a system one (OpenNI2's headers are not
  # warning-clean).
  target_link_libraries(handtrack PRIVATE OpenNI2::OpenNI2)
  message(STATUS "handtrack: OpenNI2 .oni frame source enabled (${OpenNI2_LIBRARY})")
else()
  message(STATUS "handtrack: OpenNI2 .oni frame source disabled")
endif()
