#include "point_cloud_detail.hpp"

#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>

#include "sylva/core/error.hpp"

namespace sylva::io::detail {

std::string readFileBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(path.string(), std::filesystem::exists(path, ec) ? "not a regular file"
                                                                  : "file not found");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(path.string(), "cannot read file size: " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "cannot open for reading");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  // A file that shrank between file_size and read is reported by what we got.
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

std::string truncatedProblem(std::uint64_t expectedBytes, std::uint64_t points,
                             std::uint64_t found) {
  return "truncated: expected " + std::to_string(expectedBytes) + " bytes for " +
         std::to_string(points) + " points, found " + std::to_string(found);
}

std::size_t scalarSize(Scalar s) noexcept {
  switch (s) {
    case Scalar::I8:
    case Scalar::U8: return 1;
    case Scalar::I16:
    case Scalar::U16: return 2;
    case Scalar::I32:
    case Scalar::U32:
    case Scalar::F32: return 4;
    case Scalar::I64:
    case Scalar::U64:
    case Scalar::F64: return 8;
  }
  return 1;
}

bool scalarIsInteger(Scalar s) noexcept { return s != Scalar::F32 && s != Scalar::F64; }

namespace {

template <typename T>
T loadAs(const char* p, bool bigEndian) noexcept {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  const bool swap = bigEndian != (std::endian::native == std::endian::big);
  if (swap) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace

double loadScalar(const char* p, Scalar s, bool bigEndian) noexcept {
  switch (s) {
    case Scalar::I8: return loadAs<std::int8_t>(p, bigEndian);
    case Scalar::U8: return loadAs<std::uint8_t>(p, bigEndian);
    case Scalar::I16: return loadAs<std::int16_t>(p, bigEndian);
    case Scalar::U16: return loadAs<std::uint16_t>(p, bigEndian);
    case Scalar::I32: return loadAs<std::int32_t>(p, bigEndian);
    case Scalar::U32: return loadAs<std::uint32_t>(p, bigEndian);
    case Scalar::I64: return static_cast<double>(loadAs<std::int64_t>(p, bigEndian));
    case Scalar::U64: return static_cast<double>(loadAs<std::uint64_t>(p, bigEndian));
    case Scalar::F32: return loadAs<float>(p, bigEndian);
    case Scalar::F64: return loadAs<double>(p, bigEndian);
  }
  return 0.0;
}

float toFloat(double v) noexcept {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (v > kMax) return std::numeric_limits<float>::infinity();
  if (v < -kMax) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(v);  // NaN stays NaN
}

bool toLabel(double v, std::uint32_t& out) noexcept {
  if (!(v >= 0.0 && v <= 4294967295.0) || std::floor(v) != v) return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

bool parseDouble(std::string_view token, double& out) noexcept {
  if (token.empty()) return false;
  const char* b = token.data();
  const char* e = b + token.size();
  if (*b == '+') ++b;  // from_chars refuses a leading '+', which some writers emit
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

bool parseUint64(std::string_view token, std::uint64_t& out) noexcept {
  if (token.empty()) return false;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), out);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

std::string_view nextToken(std::string_view& rest) noexcept {
  std::size_t i = 0;
  while (i < rest.size() && std::isspace(static_cast<unsigned char>(rest[i]))) ++i;
  std::size_t j = i;
  while (j < rest.size() && !std::isspace(static_cast<unsigned char>(rest[j]))) ++j;
  const std::string_view token = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return token;
}

std::string_view nextLine(std::string_view text, std::size_t& pos) noexcept {
  const std::size_t start = pos;
  std::size_t end = text.find('\n', start);
  if (end == std::string_view::npos) end = text.size();
  pos = end < text.size() ? end + 1 : end;
  std::size_t stop = end;
  if (stop > start && text[stop - 1] == '\r') --stop;
  return text.substr(start, stop - start);
}

Role roleFromName(const std::string& n) noexcept {
  if (n == "x") return kX;
  if (n == "y") return kY;
  if (n == "z") return kZ;
  if (n == "intensity" || n == "reflectance" || n == "scalar_intensity") return kIntensity;
  if (n == "label" || n == "class" || n == "scalar_label") return kLabel;
  return kNone;
}

CloudBuilder::CloudBuilder(std::string subject, std::size_t n, bool intensity, bool labels)
    : subject_(std::move(subject)) {
  cloud_.x.resize(n);
  cloud_.y.resize(n);
  cloud_.z.resize(n);
  if (intensity) cloud_.intensity.resize(n);
  if (labels) cloud_.labels.resize(n);
}

void CloudBuilder::put(std::size_t i, Role r, double v) {
  switch (r) {
    case kX: cloud_.x[i] = toFloat(v); break;
    case kY: cloud_.y[i] = toFloat(v); break;
    case kZ: cloud_.z[i] = toFloat(v); break;
    case kIntensity: cloud_.intensity[i] = toFloat(v); break;
    case kLabel:
      if (!toLabel(v, cloud_.labels[i]))
        throw Error(subject_, "point " + std::to_string(i) + ": label is not a non-negative integer");
      break;
    case kNone: break;
  }
}

void storeLe32(char* out, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}

void storeLeFloat(char* out, float v) noexcept { storeLe32(out, std::bit_cast<std::uint32_t>(v)); }

}  // namespace sylva::io::detail
