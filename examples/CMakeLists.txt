find_package(CLI11 REQUIRED)

add_executable(handtrack_demo handtrack_demo.cpp)
target_link_libraries(handtrack_demo PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json handtrack_warnings)

# The paper's quantitative evaluation (Fig. 2); see docs/results.md.
add_executable(handtrack_reproduce handtrack_reproduce.cpp)
target_link_libraries(handtrack_reproduce PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json handtrack_warnings)
target_compile_definitions(handtrack_reproduce PRIVATE HANDTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
