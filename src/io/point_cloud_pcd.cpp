// PCD reader (PCL's format, without PCL): ascii, binary and binary_compressed (LZF) data.
#include <cctype>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "point_cloud_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::io {

namespace {

using detail::Scalar;

using detail::Role;
using detail::kNone;
using detail::kX;
using detail::kY;
using detail::kZ;
using detail::kIntensity;
using detail::kLabel;

struct Field {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::uint64_t count = 1;
  Scalar scalar = Scalar::F32;
  Role role = kNone;
  std::uint64_t offset = 0;  // byte offset inside one point record
};

enum class Data { Ascii, Binary, Compressed };

struct PcdHeader {
  std::vector<Field> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  bool havePoints = false;
  Data data = Data::Ascii;
  std::size_t dataStart = 0;
  std::uint64_t pointSize = 0;
  bool hasIntensity = false, hasLabel = false;
};

bool toScalar(char type, std::size_t size, Scalar& s) {
  switch (type) {
    case 'F': s = size == 4 ? Scalar::F32 : Scalar::F64; return size == 4 || size == 8;
    case 'U':
      if (size == 1) s = Scalar::U8;
      else if (size == 2) s = Scalar::U16;
      else if (size == 4) s = Scalar::U32;
      else if (size == 8) s = Scalar::U64;
      else return false;
      return true;
    case 'I':
      if (size == 1) s = Scalar::I8;
      else if (size == 2) s = Scalar::I16;
      else if (size == 4) s = Scalar::I32;
      else if (size == 8) s = Scalar::I64;
      else return false;
      return true;
    default: return false;
  }
}

std::vector<std::string_view> tokens(std::string_view rest) {
  std::vector<std::string_view> out;
  for (std::string_view t = detail::nextToken(rest); !t.empty(); t = detail::nextToken(rest))
    out.push_back(t);
  return out;
}

PcdHeader parsePcdHeader(const std::string& path, std::string_view text) {
  PcdHeader h;
  std::size_t pos = 0;
  std::size_t lineNo = 0;
  bool haveData = false, haveFields = false, haveWidth = false;
  std::vector<std::string_view> sizes, types, counts;
  while (pos < text.size() && !haveData) {
    const std::string_view line = detail::nextLine(text, pos);
    ++lineNo;
    const std::string where = "header line " + std::to_string(lineNo) + ": ";
    const std::vector<std::string_view> t = tokens(line);
    if (t.empty() || t[0].front() == '#') continue;
    const std::string key = toLowerAscii(t[0]);
    auto one = [&](std::uint64_t& v) {
      if (t.size() != 2 || !detail::parseUint64(t[1], v))
        throw Error(path, where + "expected '" + std::string(t[0]) + " <count>'");
    };
    if (key == "version" || key == "viewpoint") continue;
    if (key == "fields") {
      for (std::size_t i = 1; i < t.size(); ++i) h.fields.push_back({std::string(t[i])});
      haveFields = true;
    } else if (key == "size") {
      sizes.assign(t.begin() + 1, t.end());
    } else if (key == "type") {
      types.assign(t.begin() + 1, t.end());
    } else if (key == "count") {
      counts.assign(t.begin() + 1, t.end());
    } else if (key == "width") {
      one(h.width);
      haveWidth = true;
    } else if (key == "height") {
      one(h.height);
    } else if (key == "points") {
      one(h.points);
      h.havePoints = true;
    } else if (key == "data") {
      const std::string d = t.size() == 2 ? toLowerAscii(t[1]) : "";
      if (d == "ascii") h.data = Data::Ascii;
      else if (d == "binary") h.data = Data::Binary;
      else if (d == "binary_compressed") h.data = Data::Compressed;
      else throw Error(path, where + "unknown DATA '" + (t.size() > 1 ? std::string(t[1]) : "") + "'");
      haveData = true;
    } else {
      throw Error(path, where + "unexpected keyword '" + std::string(t[0]) + "'");
    }
  }
  if (!haveData) throw Error(path, "truncated: header has no DATA line");
  if (!haveFields || h.fields.empty()) throw Error(path, "header has no FIELDS");
  if (!haveWidth) throw Error(path, "header has no WIDTH");
  const std::size_t nf = h.fields.size();
  if (sizes.size() != nf || types.size() != nf || (!counts.empty() && counts.size() != nf))
    throw Error(path, "FIELDS, SIZE, TYPE and COUNT list different numbers of fields");
  bool seen[6] = {false, false, false, false, false, false};
  for (std::size_t i = 0; i < nf; ++i) {
    Field& f = h.fields[i];
    std::uint64_t size = 0;
    if (!detail::parseUint64(sizes[i], size) || types[i].size() != 1 ||
        !toScalar(static_cast<char>(std::toupper(static_cast<unsigned char>(types[i][0]))),
                  static_cast<std::size_t>(size), f.scalar))
      throw Error(path, "field '" + f.name + "': unsupported TYPE/SIZE " + std::string(types[i]) +
                            "/" + std::string(sizes[i]));
    f.size = static_cast<std::size_t>(size);
    if (!counts.empty() && (!detail::parseUint64(counts[i], f.count) || f.count == 0 ||
                            f.count > (1u << 20)))
      throw Error(path, "field '" + f.name + "': bad COUNT '" + std::string(counts[i]) + "'");
    f.offset = h.pointSize;
    h.pointSize += f.size * f.count;
    const std::string n = toLowerAscii(f.name);
    const Role r = detail::roleFromName(n);
    if (r != kNone && !seen[r]) {
      if ((r == kX || r == kY || r == kZ) && f.count != 1)
        throw Error(path, "field '" + f.name + "' must have COUNT 1");
      if (f.count == 1) {
        seen[r] = true;
        f.role = r;
      }
    }
  }
  if (!seen[kX] || !seen[kY] || !seen[kZ]) throw Error(path, "fields lack x, y and z");
  h.hasIntensity = seen[kIntensity];
  h.hasLabel = seen[kLabel];
  if (h.width == 0 || h.height == 0) {
    if (h.width * h.height != 0 || (h.havePoints && h.points != 0))
      throw Error(path, "WIDTH x HEIGHT is zero but POINTS is not");
  }
  if (h.height != 0 && h.width > std::numeric_limits<std::uint64_t>::max() / h.height)
    throw Error(path, "WIDTH x HEIGHT overflows");
  const std::uint64_t wh = h.width * h.height;
  if (!h.havePoints) h.points = wh;
  if (h.points != wh)
    throw Error(path, "POINTS " + std::to_string(h.points) + " differs from WIDTH x HEIGHT " +
                          std::to_string(wh));
  if (h.height > 1 && (h.width > 0x7FFFFFFF || h.height > 0x7FFFFFFF))
    throw Error(path, "organised cloud too large");
  h.dataStart = pos;
  return h;
}

// LZF (liblzf's format, as PCL writes it). Returns false on any malformed input; never reads or
// writes outside the buffers.
bool lzfDecompress(const unsigned char* in, std::size_t inSize, unsigned char* out,
                   std::size_t outSize) {
  std::size_t ip = 0, op = 0;
  while (ip < inSize) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (op + len > outSize || ip + len > inSize) return false;
      for (std::size_t k = 0; k < len; ++k) out[op++] = in[ip++];
    } else {
      std::size_t len = ctrl >> 5;
      std::size_t back = (static_cast<std::size_t>(ctrl & 0x1Fu) << 8) + 1;
      if (ip >= inSize) return false;
      if (len == 7) {
        len += in[ip++];
        if (ip >= inSize) return false;
      }
      back += in[ip++];
      len += 2;
      if (op + len > outSize || back > op) return false;
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  return op == outSize;
}

// Organised clouds (HEIGHT > 1) get their grid and validity (finite x, y, z).
PointCloud finish(detail::CloudBuilder& b, const PcdHeader& h) {
  PointCloud& c = b.cloud();
  if (h.height > 1) {
    c.grid = {static_cast<int>(h.height), static_cast<int>(h.width)};
    c.valid.resize(c.size());
    for (std::size_t i = 0; i < c.size(); ++i)
      c.valid[i] = std::isfinite(c.x[i]) && std::isfinite(c.y[i]) && std::isfinite(c.z[i]);
  }
  return std::move(c);
}

}  // namespace

PointCloud readPcd(const std::filesystem::path& path) {
  const std::string bytes = detail::readFileBytes(path);
  const std::string p = path.string();
  const PcdHeader h = parsePcdHeader(p, bytes);
  const std::string_view data = std::string_view(bytes).substr(h.dataStart);
  const std::uint64_t n = h.points;
  if (h.data == Data::Ascii) {
    std::uint64_t tokensPerPoint = 0;
    for (const Field& f : h.fields) tokensPerPoint += f.count;
    if (n > 0 && n > (data.size() + 1) / (2 * tokensPerPoint))
      throw Error(p, "truncated: " + std::to_string(n) + " points of " +
                         std::to_string(tokensPerPoint) + " values need at least " +
                         std::to_string(2 * tokensPerPoint) + " bytes each, found " +
                         std::to_string(data.size()) + " bytes");
    detail::CloudBuilder sink(p, static_cast<std::size_t>(n), h.hasIntensity, h.hasLabel);
    std::string_view rest = data;
    for (std::uint64_t i = 0; i < n; ++i) {
      for (const Field& f : h.fields) {
        for (std::uint64_t k = 0; k < f.count; ++k) {
          const std::string_view t = detail::nextToken(rest);
          if (t.empty())
            throw Error(p, "truncated: data ends at point " + std::to_string(i) + " of " +
                               std::to_string(n));
          double v = 0;
          if (!detail::parseDouble(t, v))
            throw Error(p, "point " + std::to_string(i) + ": bad number '" +
                               std::string(t.substr(0, 32)) + "'");
          if (f.role != kNone) sink.put(static_cast<std::size_t>(i), f.role, v);
        }
      }
    }
    return finish(sink, h);
  }
  if (n > 0 && h.pointSize > std::numeric_limits<std::uint64_t>::max() / n)
    throw Error(p, "POINTS x point size overflows");
  const std::uint64_t need = n * h.pointSize;
  std::string decompressed;
  std::string_view body = data;
  if (h.data == Data::Binary) {
    if (need > data.size()) throw Error(p, detail::truncatedProblem(need, n, data.size()));
  } else {
    if (data.size() < 8)
      throw Error(p, "truncated: binary_compressed data has no size header");
    const auto u32 = [&](std::size_t off) {
      return static_cast<std::uint64_t>(detail::loadScalar(data.data() + off, Scalar::U32, false));
    };
    const std::uint64_t compressed = u32(0), uncompressed = u32(4);
    if (compressed > data.size() - 8)
      throw Error(p, "truncated: expected " + std::to_string(compressed) +
                         " compressed bytes, found " + std::to_string(data.size() - 8));
    if (uncompressed != need)
      throw Error(p, "binary_compressed holds " + std::to_string(uncompressed) +
                         " bytes, expected " + std::to_string(need) + " for " + std::to_string(n) +
                         " points");
    // LZF expands at most 88x (a 3-byte back reference yields 264 bytes): a larger claim is
    // corrupt, and refusing it bounds the allocation by the file size.
    if (uncompressed > 88 * compressed + 32)
      throw Error(p, "binary_compressed claims " + std::to_string(uncompressed) +
                         " bytes from " + std::to_string(compressed) + ", more than LZF can give");
    decompressed.resize(static_cast<std::size_t>(uncompressed));
    if (!lzfDecompress(reinterpret_cast<const unsigned char*>(data.data() + 8),
                       static_cast<std::size_t>(compressed),
                       reinterpret_cast<unsigned char*>(decompressed.data()), decompressed.size()))
      throw Error(p, "binary_compressed data is corrupt (LZF)");
    body = decompressed;
  }
  detail::CloudBuilder sink(p, static_cast<std::size_t>(n), h.hasIntensity, h.hasLabel);
  for (const Field& f : h.fields) {
    if (f.role == kNone) continue;
    for (std::uint64_t i = 0; i < n; ++i) {
      // binary: one record per point; binary_compressed: field-major (all x, then all y, ...).
      const std::uint64_t off = h.data == Data::Binary ? i * h.pointSize + f.offset
                                                       : f.offset * n + i * f.size;
      sink.put(static_cast<std::size_t>(i), f.role, detail::loadScalar(body.data() + off, f.scalar, false));
    }
  }
  return finish(sink, h);
}

}  // namespace sylva::io
