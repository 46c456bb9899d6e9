// A main for the fuzz targets without libFuzzer: calls LLVMFuzzerTestOneInput on every file of
// the folders given (in name order), so that the seed corpora and the regression inputs of fixed
// crashes replay under ctest in every build (fuzz.replay.<name>). An input that crashes, leaks
// (under a sanitizer) or breaks a target's invariant ends the process as it would end libFuzzer.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FOLDER_OR_FILE... [--optional FOLDER...]\n", argv[0]);
    return 2;
  }
  std::size_t replayed = 0;
  bool optional = false;  // after --optional: a missing folder is no error (no regressions yet)
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--optional") {
      optional = true;
      continue;
    }
    std::vector<fs::path> files;
    std::error_code ec;
    if (optional && !fs::exists(argv[i], ec)) continue;
    if (fs::is_regular_file(argv[i], ec)) {
      files.emplace_back(argv[i]);
    } else if (fs::is_directory(argv[i], ec)) {
      for (const fs::directory_entry& entry : fs::directory_iterator(argv[i], ec)) {
        if (entry.is_regular_file(ec)) files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
    }
    if (files.empty()) {
      std::fprintf(stderr, "%s: %s: no such file, or a folder without files\n", argv[0], argv[i]);
      return 1;
    }
    for (const fs::path& file : files) {
      std::ifstream in(file, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
      if (in.bad()) {
        std::fprintf(stderr, "%s: %s: cannot be read\n", argv[0], file.c_str());
        return 1;
      }
      std::fprintf(stderr, "replaying %s (%zu bytes)\n", file.c_str(), bytes.size());
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++replayed;
    }
  }
  std::printf("replayed %zu inputs\n", replayed);
  return 0;
}
