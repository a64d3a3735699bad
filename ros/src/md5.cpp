// RFC 1321 MD5, written from the RFC's description (section 3): 64-byte blocks, four rounds of 16
// steps, little-endian words, the message padded with 0x80, zeros and its bit length.
#include "sylva_ros/md5.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace sylva::ros1 {

namespace {

struct Md5Tables {
  std::array<std::uint32_t, 64> sine{};  // T[i] = floor(2^32 |sin(i + 1)|)
  Md5Tables() {
    for (int i = 0; i < 64; ++i) sine[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(std::floor(4294967296.0 * std::fabs(std::sin(i + 1.0))));
  }
};

constexpr std::array<int, 64> kMd5Shifts = {7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22,
                                            5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20,
                                            4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23,
                                            6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21};

std::uint32_t md5RotateLeft(std::uint32_t x, int c) { return (x << c) | (x >> (32 - c)); }

void md5Block(const unsigned char* block, std::array<std::uint32_t, 4>& state, const Md5Tables& t) {
  std::uint32_t m[16];
  for (int i = 0; i < 16; ++i)
    m[i] = static_cast<std::uint32_t>(block[4 * i]) | static_cast<std::uint32_t>(block[4 * i + 1]) << 8 |
           static_cast<std::uint32_t>(block[4 * i + 2]) << 16 | static_cast<std::uint32_t>(block[4 * i + 3]) << 24;
  std::uint32_t a = state[0], b = state[1], c = state[2], d = state[3];
  for (int i = 0; i < 64; ++i) {
    std::uint32_t f;
    int g;
    if (i < 16) {
      f = (b & c) | (~b & d);
      g = i;
    } else if (i < 32) {
      f = (d & b) | (~d & c);
      g = (5 * i + 1) % 16;
    } else if (i < 48) {
      f = b ^ c ^ d;
      g = (3 * i + 5) % 16;
    } else {
      f = c ^ (b | ~d);
      g = (7 * i) % 16;
    }
    const std::uint32_t rotated = a + f + t.sine[static_cast<std::size_t>(i)] + m[g];
    a = d;
    d = c;
    c = b;
    b = b + md5RotateLeft(rotated, kMd5Shifts[static_cast<std::size_t>(i)]);
  }
  state[0] += a;
  state[1] += b;
  state[2] += c;
  state[3] += d;
}

}  // namespace

std::string md5Hex(std::string_view bytes) {
  static const Md5Tables tables;
  std::array<std::uint32_t, 4> state = {0x67452301u, 0xefcdab89u, 0x98badcfeu, 0x10325476u};
  const std::size_t full = bytes.size() / 64;
  for (std::size_t k = 0; k < full; ++k) md5Block(reinterpret_cast<const unsigned char*>(bytes.data()) + 64 * k, state, tables);
  // Tail: the remaining bytes, 0x80, zeros to 56 mod 64, then the length in bits (little-endian).
  unsigned char tail[128] = {};
  const std::size_t rest = bytes.size() - 64 * full;
  for (std::size_t k = 0; k < rest; ++k) tail[k] = static_cast<unsigned char>(bytes[64 * full + k]);
  tail[rest] = 0x80;
  const std::size_t tailLength = rest < 56 ? 64 : 128;
  const std::uint64_t bits = static_cast<std::uint64_t>(bytes.size()) * 8u;
  for (int k = 0; k < 8; ++k) tail[tailLength - 8 + static_cast<std::size_t>(k)] = static_cast<unsigned char>(bits >> (8 * k));
  for (std::size_t off = 0; off < tailLength; off += 64) md5Block(tail + off, state, tables);
  std::string hex;
  hex.reserve(32);
  char buf[3];
  for (std::uint32_t word : state)
    for (int k = 0; k < 4; ++k) {
      std::snprintf(buf, sizeof buf, "%02x", static_cast<unsigned>((word >> (8 * k)) & 0xffu));
      hex += buf;
    }
  return hex;
}

}  // namespace sylva::ros1
