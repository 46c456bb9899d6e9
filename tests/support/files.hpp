// Small file helpers shared by the tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace handtrack::test {

/// The whole content of a file, byte for byte.
inline std::string readFile(const std::filesystem::path& path) {
  std::string bytes(std::filesystem::file_size(path), '\0');
  std::ifstream(path, std::ios::binary)
      .read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

}  // namespace handtrack::test
