// Internal helpers of the frame sources and writers: index files (TUM's depth.txt, frames.txt),
// the numbers in them, and folders of numbered files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace handtrack::io::detail {

/// One non-comment line of an index file, split at whitespace.
struct IndexLine {
  int line_number = 0;
  std::vector<std::string> fields;
};

/// The lines of an index file that are neither blank nor "#" comments. RuntimeError when the file
/// is missing or cannot be read.
std::vector<IndexLine> readIndexFile(const std::string& path);

/// `text` parsed as a finite number; InvalidArgument "<path>:<line>: <what> ..." otherwise.
double parseNumber(const std::string& text, const std::string& path, int line,
                   const std::string& what);

/// The shortest fixed-point decimal that parses back to exactly `value`.
std::string formatNumber(double value);

/// A file whose name carries a frame number.
struct NumberedFile {
  std::int64_t number = 0;  ///< the number the digits spell
  std::string digits;       ///< the digits as written in the name
  std::string path;         ///< directory / name
};

/// The files in `directory` named <prefix><digits><suffix>, sorted by number. InvalidArgument
/// when two files carry the same number (e.g. 01 and 001); RuntimeError when the directory
/// cannot be listed.
std::vector<NumberedFile> listNumberedFiles(const std::string& directory, const std::string& prefix,
                                            const std::string& suffix);

}  // namespace handtrack::io::detail
