include(GenerateExportHeader)

add_library(handtrack
  model/hand_pose.cpp
  model/hand_description.cpp
  model/hand_model.cpp
)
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
target_link_libraries(handtrack
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> Threads::Threads $<BUILD_INTERFACE:handtrack_warnings>)
