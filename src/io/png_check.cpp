// The structural PNG check (png_check.hpp): the chunk walk with its CRC-32.
#include "io/png_check.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "io/frame_checks.hpp"

namespace handtrack::io::detail {

namespace {

// CRC-32 (ISO 3309, the one PNG uses) of `n` bytes, table-driven.
std::uint32_t crc32(const unsigned char* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::uint32_t bigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P',  'N',  'G',
                                                        '\r', '\n', 0x1A, '\n'};

}  // namespace

bool hasPngSignature(const std::vector<unsigned char>& bytes) {
  return bytes.size() >= kPngSignature.size() &&
         std::equal(kPngSignature.begin(), kPngSignature.end(), bytes.begin());
}

void checkPngStructure(const std::vector<unsigned char>& bytes, const std::string& path,
                       const std::string& context) {
  std::size_t pos = kPngSignature.size();
  bool first = true;
  while (true) {
    if (bytes.size() - pos < 12) {
      throwInvalid(
          context, path,
          "truncated PNG: " + std::to_string(bytes.size()) + " bytes end before the IEND chunk");
    }
    const std::uint32_t length = bigEndian32(&bytes[pos]);
    const std::string type(reinterpret_cast<const char*>(&bytes[pos + 4]), 4);
    if (length > bytes.size() - pos - 12) {
      throwInvalid(context, path,
                   "truncated PNG: chunk '" + type + "' at byte " + std::to_string(pos) +
                       " declares " + std::to_string(length) + " bytes but the file ends after " +
                       std::to_string(bytes.size()) + " bytes");
    }
    if (first && type != "IHDR") {
      throwInvalid(context, path, "corrupt PNG: the first chunk is '" + type + "', not 'IHDR'");
    }
    first = false;
    const std::uint32_t stored = bigEndian32(&bytes[pos + 8 + length]);
    if (crc32(&bytes[pos + 4], std::size_t{length} + 4) != stored) {
      throwInvalid(
          context, path,
          "corrupt PNG: CRC mismatch in chunk '" + type + "' at byte " + std::to_string(pos));
    }
    pos += 12 + length;
    if (type == "IEND") return;
  }
}

}  // namespace handtrack::io::detail
