find_package(CLI11 REQUIRED)

add_executable(handtrack_demo handtrack_demo.cpp)
target_link_libraries(handtrack_demo PRIVATE handtrack::handtrack CLI11::CLI11
  nlohmann_json::nlohmann_json handtrack_warnings)
