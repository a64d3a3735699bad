// Readers shared by the frame-dataset kinds. Contract: frame_files.hpp.
#include "frame_files.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include <yaml-cpp/yaml.h>

#include "image_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::io::detail {
namespace fs = std::filesystem;

namespace {

// Calibration and class files are a few kB; anything much larger is the wrong file.
constexpr std::uintmax_t kMaxTextBytes = 16u << 20;

std::string readSmallText(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(path.string(), "file not found");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(path.string(), "cannot read file size: " + ec.message());
  if (size > kMaxTextBytes) throw Error(path.string(), "file of " + std::to_string(size) + " bytes is too large for a text file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool parseFrameNumber(std::string_view token, double& out) {
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && end == token.data() + token.size();
}

void flattenYaml(const YAML::Node& node, const std::string& key, CalibrationTable& table) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string name = kv.first.as<std::string>();
      flattenYaml(kv.second, key.empty() ? name : key + "." + name, table);
    }
  } else if (node.IsSequence()) {
    std::vector<double> values;
    for (const auto& v : node) {
      double d = 0;
      if (!v.IsScalar() || !parseFrameNumber(v.Scalar(), d)) return;  // not a numeric row: text only
      values.push_back(d);
    }
    if (!values.empty()) table.values[key] = std::move(values);
  } else if (node.IsScalar()) {
    double d = 0;
    if (parseFrameNumber(node.Scalar(), d)) table.values[key] = {d};
  }
}

}  // namespace

std::map<std::string, fs::path> filesByStem(const fs::path& dir, const std::string& ext) {
  std::map<std::string, fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ext) out.emplace(entry.path().stem().string(), entry.path());
  }
  if (ec) throw Error(dir.string(), "cannot list folder: " + ec.message());
  return out;
}

CalibrationTable readTextCalibration(const fs::path& path, const std::string& format) {
  CalibrationTable table;
  table.format = format;
  table.source = path.string();
  table.text = readSmallText(path);
  std::istringstream lines(table.text);
  std::string line;
  int lineNo = 0;
  while (std::getline(lines, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const std::size_t colon = line.find(':');
    std::string key = colon == std::string::npos ? "values" : line.substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    std::istringstream tokens(colon == std::string::npos ? line : line.substr(colon + 1));
    std::vector<double> values;
    std::string token;
    while (tokens >> token) {
      double d = 0;
      if (!parseFrameNumber(token, d))
        throw Error(path.string() + ":" + std::to_string(lineNo), "'" + token + "' is not a number");
      values.push_back(d);
    }
    if (key.empty() || values.empty())
      throw Error(path.string() + ":" + std::to_string(lineNo), "expected 'KEY: numbers'");
    table.values[key] = std::move(values);
  }
  if (table.values.empty()) throw Error(path.string(), "no calibration values");
  return table;
}

CalibrationTable readYamlCalibration(const fs::path& path, const std::string& format) {
  CalibrationTable table;
  table.format = format;
  table.source = path.string();
  table.text = readSmallText(path);
  try {
    flattenYaml(YAML::Load(table.text), "", table);
  } catch (const YAML::Exception& e) {
    throw Error(path.string(), "YAML error: " + std::string(e.what()));
  }
  if (table.values.empty()) throw Error(path.string(), "no numeric calibration values");
  return table;
}

std::shared_ptr<const Ontology> readYamlOntology(const fs::path& path) {
  if (!fs::is_regular_file(path)) return nullptr;
  try {
    const YAML::Node root = YAML::Load(readSmallText(path));
    const YAML::Node labels = root["labels"];
    if (!labels || !labels.IsMap()) throw Error(path.string(), "no 'labels:' map of id: name");
    const YAML::Node colours = root["color_map"];
    std::vector<OntologyClass> classes;
    for (const auto& kv : labels) {
      OntologyClass c;
      c.id = kv.first.as<int>();
      c.name = kv.second.as<std::string>();
      if (colours && colours[c.id] && colours[c.id].IsSequence() && colours[c.id].size() == 3)
        c.colorBgr = cv::Vec3b(colours[c.id][0].as<unsigned char>(), colours[c.id][1].as<unsigned char>(),
                               colours[c.id][2].as<unsigned char>());
      classes.push_back(std::move(c));
    }
    return std::make_shared<const Ontology>(std::move(classes));
  } catch (const YAML::Exception& e) {
    throw Error(path.string(), "YAML error: " + std::string(e.what()));
  } catch (const Error& e) {
    if (e.subject() == path.string()) throw;
    throw Error(path.string(), e.problem());
  }
}

std::shared_ptr<const Ontology> readCsvOntology(const fs::path& path) {
  if (!fs::is_regular_file(path)) return nullptr;
  std::istringstream lines(readSmallText(path));
  std::string line;
  std::vector<OntologyClass> classes;
  int lineNo = 0;
  while (std::getline(lines, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (lineNo == 1 || line.empty()) continue;  // header id,name,r,g,b
    std::istringstream fields(line);
    std::string id, name, r, g, b;
    double vid = 0, vr = 0, vg = 0, vb = 0;
    if (!std::getline(fields, id, ',') || !std::getline(fields, name, ',') || !std::getline(fields, r, ',') ||
        !std::getline(fields, g, ',') || !std::getline(fields, b) || !parseFrameNumber(id, vid) || !parseFrameNumber(r, vr) ||
        !parseFrameNumber(g, vg) || !parseFrameNumber(b, vb))
      throw Error(path.string() + ":" + std::to_string(lineNo), "expected id,name,r,g,b");
    classes.push_back({static_cast<int>(vid), name,
                       cv::Vec3b(cv::saturate_cast<uchar>(vb), cv::saturate_cast<uchar>(vg), cv::saturate_cast<uchar>(vr))});
  }
  try {
    return std::make_shared<const Ontology>(std::move(classes));
  } catch (const Error& e) {
    throw Error(path.string(), e.problem());
  }
}

cv::Mat readPlane(const fs::path& path, unsigned depths, cv::Size expected) {
  const std::string subject = path.string();
  const cv::Mat plane = toSingleChannel(readImageFile(path), subject);
  if ((depths & (1u << plane.depth())) == 0) {
    std::string allowed;
    for (int d : {CV_8U, CV_16U, CV_32F})
      if (depths & (1u << d)) allowed += (allowed.empty() ? "" : " or ") + depthName(d);
    throw Error(subject, "expected a " + allowed + " image, found " + depthName(plane.depth()));
  }
  if (expected != cv::Size() && plane.size() != expected)
    throw Error(subject, "size " + sizeText(plane.size()) + " differs from the image size " + sizeText(expected));
  return plane;
}

cv::Mat readFlo(const fs::path& path, cv::Size expected) {
  const std::string subject = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(subject, "file not found");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec || size < 12) throw Error(subject, "truncated: a .flo file has a 12-byte header");
  std::ifstream in(path, std::ios::binary);
  float magic = 0;
  std::int32_t w = 0, h = 0;
  in.read(reinterpret_cast<char*>(&magic), 4);
  in.read(reinterpret_cast<char*>(&w), 4);
  in.read(reinterpret_cast<char*>(&h), 4);
  if (!in || magic != 202021.25f) throw Error(subject, "not a Middlebury .flo file (bad magic number)");
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536) throw Error(subject, "bad flow size " + std::to_string(w) + "x" + std::to_string(h));
  const std::uintmax_t want = 12 + static_cast<std::uintmax_t>(w) * static_cast<std::uintmax_t>(h) * 8;
  if (size != want)
    throw Error(subject, "truncated: expected " + std::to_string(want) + " bytes for " + std::to_string(w) + "x" +
                             std::to_string(h) + ", found " + std::to_string(size));
  cv::Mat flow(h, w, CV_32FC2);
  for (int y = 0; y < h; ++y) in.read(reinterpret_cast<char*>(flow.ptr(y)), static_cast<std::streamsize>(w) * 8);
  if (!in) throw Error(subject, "read error");
  if (expected != cv::Size() && flow.size() != expected)
    throw Error(subject, "size " + sizeText(flow.size()) + " differs from the image size " + sizeText(expected));
  return flow;
}

std::optional<std::string> lineOf(const fs::path& path, int k) {
  std::ifstream in(path);
  if (!in) throw Error(path.string(), "cannot open");
  std::string line;
  for (int i = 0; i <= k; ++i)
    if (!std::getline(in, line)) return std::nullopt;
  return line;
}

std::optional<std::vector<double>> poseRow(const fs::path& path, int k) {
  const std::optional<std::string> line = lineOf(path, k);
  if (!line) return std::nullopt;
  std::istringstream ss(*line);
  std::vector<double> row;
  double v = 0;
  while (ss >> v) row.push_back(v);
  if (row.size() != 12) throw Error(path.string() + ":" + std::to_string(k + 1), "expected 12 numbers (3x4 pose)");
  return row;
}

void requireFile(const FrameItem& item, const std::string& role) {
  const fs::path* p = item.file(role);
  if (p == nullptr) throw Error(item.id, "item has no '" + role + "' file");
  std::error_code ec;
  if (!fs::is_regular_file(*p, ec)) throw Error(p->string(), "file not found");
}

CameraImage readCamera(const FrameItem& item, const std::string& name, const std::string& layout,
                       const std::vector<std::string>& roles) {
  const BandLayout& l = findLayout(layout);
  if (roles.size() != l.slots.size())
    throw Error(item.id, "layout '" + layout + "' needs " + std::to_string(l.slots.size()) + " file(s)");
  std::vector<fs::path> files;
  for (const std::string& role : roles) {
    requireFile(item, role);
    files.push_back(*item.file(role));
  }
  CameraImage cam;
  cam.name = name;
  cam.layout = layout;
  cam.image = readImage(l, files);
  cam.source = files.front().string();
  return cam;
}

}  // namespace sylva::io::detail
