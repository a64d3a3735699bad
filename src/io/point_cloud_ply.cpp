// PLY reader (ascii, binary_little_endian, binary_big_endian) and coloured PLY writer.
// The reader walks every element in file order so that faces or other elements before or after
// the vertices are skipped correctly, list properties included.
#include <algorithm>
#include <array>
#include <charconv>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "point_cloud_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/point_cloud_io.hpp"

namespace sylva::io {

namespace {

using detail::Scalar;

enum class Format { Ascii, BinaryLe, BinaryBe };
using detail::Role;
using detail::kNone;
using detail::kX;
using detail::kY;
using detail::kZ;
using detail::kIntensity;
using detail::kLabel;

struct Property {
  std::string name;
  Scalar type = Scalar::F32;
  bool list = false;
  Scalar countType = Scalar::U8;
  Role role = kNone;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
};

bool scalarFromName(std::string_view n, Scalar& s) {
  static const std::array<std::pair<std::string_view, Scalar>, 18> kNames{{
      {"char", Scalar::I8},     {"int8", Scalar::I8},      {"uchar", Scalar::U8},
      {"uint8", Scalar::U8},    {"short", Scalar::I16},    {"int16", Scalar::I16},
      {"ushort", Scalar::U16},  {"uint16", Scalar::U16},   {"int", Scalar::I32},
      {"int32", Scalar::I32},   {"uint", Scalar::U32},     {"uint32", Scalar::U32},
      {"float", Scalar::F32},   {"float32", Scalar::F32},  {"double", Scalar::F64},
      {"float64", Scalar::F64}, {"int64", Scalar::I64},    {"uint64", Scalar::U64},
  }};
  for (const auto& [name, type] : kNames)
    if (name == n) {
      s = type;
      return true;
    }
  return false;
}

struct PlyHeader {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::size_t dataStart = 0;
  int vertexElement = -1;
  bool hasIntensity = false, hasLabel = false;
};

PlyHeader parsePlyHeader(const std::string& path, std::string_view text) {
  PlyHeader h;
  std::size_t pos = 0;
  if (detail::nextLine(text, pos) != "ply") throw Error(path, "not a PLY file (no 'ply' magic)");
  bool haveFormat = false, ended = false;
  std::size_t lineNo = 1;
  while (pos < text.size()) {
    std::string_view rest = detail::nextLine(text, pos);
    ++lineNo;
    const std::string where = "header line " + std::to_string(lineNo) + ": ";
    const std::string_view key = detail::nextToken(rest);
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      const std::string_view f = detail::nextToken(rest);
      if (f == "ascii") h.format = Format::Ascii;
      else if (f == "binary_little_endian") h.format = Format::BinaryLe;
      else if (f == "binary_big_endian") h.format = Format::BinaryBe;
      else throw Error(path, where + "unknown format '" + std::string(f) + "'");
      haveFormat = true;
    } else if (key == "element") {
      Element e;
      e.name = std::string(detail::nextToken(rest));
      if (e.name.empty() || !detail::parseUint64(detail::nextToken(rest), e.count))
        throw Error(path, where + "expected 'element <name> <count>'");
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) throw Error(path, where + "property before any element");
      Property p;
      std::string_view t = detail::nextToken(rest);
      if (t == "list") {
        p.list = true;
        if (!scalarFromName(detail::nextToken(rest), p.countType) ||
            !detail::scalarIsInteger(p.countType))
          throw Error(path, where + "list count type must be an integer type");
        t = detail::nextToken(rest);
      }
      if (!scalarFromName(t, p.type))
        throw Error(path, where + "unknown property type '" + std::string(t) + "'");
      p.name = std::string(detail::nextToken(rest));
      if (p.name.empty()) throw Error(path, where + "property without a name");
      h.elements.back().props.push_back(std::move(p));
    } else {
      throw Error(path, where + "unexpected keyword '" + std::string(key) + "'");
    }
  }
  if (!ended) throw Error(path, "truncated: header has no end_header line");
  if (!haveFormat) throw Error(path, "header has no format line");
  h.dataStart = pos;
  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    Element& e = h.elements[i];
    if (e.props.empty() && e.count > 0)
      throw Error(path, "element '" + e.name + "' has no properties");
    if (e.name != "vertex" || h.vertexElement >= 0) continue;
    h.vertexElement = static_cast<int>(i);
    bool seen[6] = {false, false, false, false, false, false};
    for (Property& p : e.props) {
      const Role r = detail::roleFromName(toLowerAscii(p.name));
      if (r == kNone || p.list || seen[r]) continue;  // first matching scalar property wins
      seen[r] = true;
      p.role = r;
    }
    if (!seen[kX] || !seen[kY] || !seen[kZ])
      throw Error(path, "vertex element lacks scalar x, y and z properties");
    h.hasIntensity = seen[kIntensity];
    h.hasLabel = seen[kLabel];
  }
  if (h.vertexElement < 0) throw Error(path, "no vertex element");
  return h;
}

std::uint64_t minRecordBytes(const Element& e) {
  std::uint64_t b = 0;
  for (const Property& p : e.props) b += detail::scalarSize(p.list ? p.countType : p.type);
  return b;
}

PointCloud readBinary(const std::string& path, std::string_view text, const PlyHeader& h) {
  const bool be = h.format == Format::BinaryBe;
  std::size_t pos = h.dataStart;
  PointCloud result;
  for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
    const Element& e = h.elements[ei];
    const bool isVertex = static_cast<int>(ei) == h.vertexElement;
    const std::uint64_t minRec = minRecordBytes(e);
    const std::uint64_t remaining = text.size() - pos;
    if (e.count > 0 && e.count > remaining / minRec) {
      const std::uint64_t need = e.count > std::numeric_limits<std::uint64_t>::max() / minRec
                                     ? std::numeric_limits<std::uint64_t>::max()
                                     : e.count * minRec;
      throw Error(path, detail::truncatedProblem(need, e.count, remaining) + " of element '" +
                            e.name + "'");
    }
    std::optional<detail::CloudBuilder> sink;
    if (isVertex) sink.emplace(path, static_cast<std::size_t>(e.count), h.hasIntensity, h.hasLabel);
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (const Property& p : e.props) {
        if (!p.list) {
          const std::size_t sz = detail::scalarSize(p.type);
          if (text.size() - pos < sz)
            throw Error(path, "truncated: element '" + e.name + "' ends inside record " +
                                  std::to_string(i));
          if (sink && p.role != kNone) sink->put(i, p.role, detail::loadScalar(text.data() + pos, p.type, be));
          pos += sz;
          continue;
        }
        const std::size_t csz = detail::scalarSize(p.countType);
        if (text.size() - pos < csz)
          throw Error(path, "truncated: element '" + e.name + "' ends inside record " +
                                std::to_string(i));
        const double c = detail::loadScalar(text.data() + pos, p.countType, be);
        pos += csz;
        // Signed count types can be negative; 64-bit ones can exceed what a cast may take.
        if (!(c >= 0.0) || c > 1.0e18)
          throw Error(path, "bad list length in element '" + e.name + "'");
        const std::uint64_t items = static_cast<std::uint64_t>(c);
        const std::uint64_t isz = detail::scalarSize(p.type);
        if (items > (text.size() - pos) / isz)
          throw Error(path, "truncated: list of " + std::to_string(items) + " items in element '" +
                                e.name + "' runs past the end of the file");
        pos += items * isz;
      }
    }
    if (sink) result = std::move(sink->cloud());
    if (isVertex) break;  // nothing after the vertices is needed
  }
  return result;
}

PointCloud readAscii(const std::string& path, std::string_view text, const PlyHeader& h) {
  std::string_view rest = text.substr(h.dataStart);
  PointCloud result;
  for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
    const Element& e = h.elements[ei];
    const bool isVertex = static_cast<int>(ei) == h.vertexElement;
    // Every value is at least one character plus a separator.
    const std::uint64_t perRecord = 2 * e.props.size();
    if (e.count > 0 && e.count > (rest.size() + 1) / perRecord)
      throw Error(path, "truncated: " + std::to_string(e.count) + " records of element '" +
                            e.name + "' need at least " + std::to_string(perRecord) +
                            " bytes each, found " + std::to_string(rest.size()) + " bytes");
    std::optional<detail::CloudBuilder> sink;
    if (isVertex) sink.emplace(path, static_cast<std::size_t>(e.count), h.hasIntensity, h.hasLabel);
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (const Property& p : e.props) {
        std::uint64_t items = 1;
        if (p.list) {
          const std::string_view t = detail::nextToken(rest);
          if (t.empty()) throw Error(path, "truncated: element '" + e.name + "' ends at record " + std::to_string(i));
          if (!detail::parseUint64(t, items))
            throw Error(path, "bad list length '" + std::string(t) + "' in element '" + e.name + "'");
        }
        for (std::uint64_t k = 0; k < items; ++k) {
          const std::string_view t = detail::nextToken(rest);
          if (t.empty())
            throw Error(path, "truncated: element '" + e.name + "' ends at record " +
                                  std::to_string(i) + " of " + std::to_string(e.count));
          double v = 0;
          if (!detail::parseDouble(t, v))
            throw Error(path, "bad number '" + std::string(t.substr(0, 32)) + "' in element '" +
                                  e.name + "' record " + std::to_string(i));
          if (sink && !p.list && p.role != kNone) sink->put(i, p.role, v);
        }
      }
    }
    if (sink) result = std::move(sink->cloud());
    if (isVertex) break;
  }
  return result;
}

void appendFloat(std::string& out, float v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

}  // namespace

PointCloud readPly(const std::filesystem::path& path) {
  const std::string bytes = detail::readFileBytes(path);
  const std::string p = path.string();
  const PlyHeader h = parsePlyHeader(p, bytes);
  return h.format == Format::Ascii ? readAscii(p, bytes, h) : readBinary(p, bytes, h);
}

std::string encodeColoredPly(const PointCloud& cloud, const std::vector<cv::Vec3b>& colorsBgr,
                             const std::string& subject, const PlyWriteOptions& options) {
  cloud.validate();
  const std::size_t n = cloud.size();
  if (colorsBgr.size() != n)
    throw Error(subject, "expected " + std::to_string(n) + " colours, found " +
                                   std::to_string(colorsBgr.size()));
  const bool wi = options.intensity && cloud.hasIntensity();
  const bool wl = options.labels && cloud.hasLabels();
  const bool ascii = options.encoding == PlyEncoding::Ascii;
  std::string out = "ply\nformat ";
  out += ascii ? "ascii" : "binary_little_endian";
  out += " 1.0\ncomment written by sylva\nelement vertex " + std::to_string(n) +
         "\nproperty float x\nproperty float y\nproperty float z\n";
  if (wi) out += "property float intensity\n";
  if (wl) out += "property uint label\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  const std::size_t header = out.size();
  if (ascii) {
    out.reserve(header + n * 48);
    for (std::size_t i = 0; i < n; ++i) {
      appendFloat(out, cloud.x[i]);
      out += ' ';
      appendFloat(out, cloud.y[i]);
      out += ' ';
      appendFloat(out, cloud.z[i]);
      if (wi) {
        out += ' ';
        appendFloat(out, cloud.intensity[i]);
      }
      if (wl) out += ' ' + std::to_string(cloud.labels[i]);
      const cv::Vec3b c = colorsBgr[i];
      out += ' ' + std::to_string(c[2]) + ' ' + std::to_string(c[1]) + ' ' + std::to_string(c[0]) + '\n';
    }
  } else {
    const std::size_t rec = 12 + (wi ? 4 : 0) + (wl ? 4 : 0) + 3;
    out.resize(header + n * rec);
    char* o = out.data() + header;
    for (std::size_t i = 0; i < n; ++i) {
      detail::storeLeFloat(o, cloud.x[i]);
      detail::storeLeFloat(o + 4, cloud.y[i]);
      detail::storeLeFloat(o + 8, cloud.z[i]);
      o += 12;
      if (wi) {
        detail::storeLeFloat(o, cloud.intensity[i]);
        o += 4;
      }
      if (wl) {
        detail::storeLe32(o, cloud.labels[i]);
        o += 4;
      }
      const cv::Vec3b c = colorsBgr[i];
      o[0] = static_cast<char>(c[2]);
      o[1] = static_cast<char>(c[1]);
      o[2] = static_cast<char>(c[0]);
      o += 3;
    }
  }
  return out;
}

void writeColoredPly(const std::filesystem::path& path, const PointCloud& cloud,
                     const std::vector<cv::Vec3b>& colorsBgr, const PlyWriteOptions& options) {
  writeFileAtomic(path, encodeColoredPly(cloud, colorsBgr, path.string(), options));
}

void writeColoredPly(const std::filesystem::path& path, const PointCloud& cloud,
                     const Ontology& ontology, const PlyWriteOptions& options) {
  std::vector<cv::Vec3b> colors(cloud.size(), ontology.unknownColor());
  if (cloud.hasLabels() && cloud.labels.size() == cloud.size()) {
    // Ontologies are small; a table keyed by id keeps this O(points + classes).
    std::vector<std::pair<std::uint32_t, cv::Vec3b>> table;
    for (const OntologyClass& c : ontology.classes())
      table.emplace_back(static_cast<std::uint32_t>(c.id), c.colorBgr);
    std::sort(table.begin(), table.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < colors.size(); ++i) {
      const auto it = std::lower_bound(
          table.begin(), table.end(), cloud.labels[i],
          [](const auto& e, std::uint32_t id) { return e.first < id; });
      if (it != table.end() && it->first == cloud.labels[i]) colors[i] = it->second;
    }
  }
  writeColoredPly(path, cloud, colors, options);
}

}  // namespace sylva::io
