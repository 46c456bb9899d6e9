// Index files, numbers and numbered files (index_files.hpp).
#include "io/index_files.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>
#include <utility>

#include <handtrack/errors.hpp>

namespace handtrack::io::detail {

namespace fs = std::filesystem;

std::vector<IndexLine> readIndexFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw RuntimeError(path + ": index file does not exist");
  }
  std::ifstream in(path);
  if (!in) throw RuntimeError(path + ": index file cannot be opened for reading");
  std::vector<IndexLine> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    std::istringstream fields(text);
    IndexLine line;
    line.line_number = number;
    for (std::string field; fields >> field;) line.fields.push_back(field);
    if (line.fields.empty() || line.fields.front().front() == '#') continue;
    lines.push_back(std::move(line));
  }
  if (in.bad()) throw RuntimeError(path + ": read error");
  return lines;
}

double parseNumber(const std::string& text, const std::string& path, int line,
                   const std::string& what) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw InvalidArgument(path + ":" + std::to_string(line) + ": " + what +
                          " must be a finite number, got '" + text + "'");
  }
  return value;
}

std::string formatNumber(double value) {
  std::array<char, 400> buffer{};
  const auto [ptr, ec] =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::fixed);
  if (ec != std::errc()) {
    throw InvalidArgument("formatNumber: cannot format " + std::to_string(value));
  }
  return std::string(buffer.data(), ptr);
}

std::vector<NumberedFile> listNumberedFiles(const std::string& directory, const std::string& prefix,
                                            const std::string& suffix) {
  std::map<std::int64_t, NumberedFile> found;
  std::error_code ec;
  fs::directory_iterator it(directory, ec);
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() ||
        name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    std::int64_t number = 0;
    const auto [ptr, conv] = std::from_chars(digits.data(), digits.data() + digits.size(), number);
    if (conv != std::errc() || ptr != digits.data() + digits.size()) {
      throw InvalidArgument(it->path().string() + ": frame number " + digits + " is out of range");
    }
    auto [pos, inserted] = found.emplace(number, NumberedFile{number, digits, it->path().string()});
    if (!inserted) {
      throw InvalidArgument(directory + ": files " + pos->second.path + " and " +
                            it->path().string() + " carry the same frame number " +
                            std::to_string(number));
    }
  }
  if (ec) throw RuntimeError(directory + ": cannot list the directory: " + ec.message());
  std::vector<NumberedFile> files;
  files.reserve(found.size());
  for (auto& entry : found) files.push_back(std::move(entry.second));
  return files;
}

}  // namespace handtrack::io::detail
