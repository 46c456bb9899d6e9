// Internal: the structural check of a PNG file before it is decoded, so that a truncated or
// corrupt file gives a clear error instead of reaching libpng.
#pragma once

#include <string>
#include <vector>

namespace handtrack::io::detail {

/// Whether `bytes` start with the PNG signature.
bool hasPngSignature(const std::vector<unsigned char>& bytes);

/// Walks the PNG's chunks: each must fit in the file and match its CRC, the first must be IHDR and
/// the walk must reach IEND. Throws InvalidArgument "<context>: <path>: <problem>" saying where
/// the file breaks.
void checkPngStructure(const std::vector<unsigned char>& bytes, const std::string& path,
                       const std::string& context);

}  // namespace handtrack::io::detail
