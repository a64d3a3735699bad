// Disparity readers (contract in the header).
#include "sylva/io/disparity_io.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include "image_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::io {
namespace {

namespace fs = std::filesystem;

bool hasPfmExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return ext == ".pfm";
}

// One whitespace-separated header token of a PFM file (bounded: headers are a few bytes).
std::string pfmToken(std::istream& in, const std::string& subject) {
  std::string t;
  int c = in.get();
  while (c != EOF && std::isspace(c)) c = in.get();
  while (c != EOF && !std::isspace(c) && t.size() < 32) {
    t.push_back(static_cast<char>(c));
    c = in.get();
  }
  if (t.empty() || t.size() >= 32) throw Error(subject, "not a PFM file (bad header)");
  return t;
}

}  // namespace

cv::Mat readPfm(const fs::path& path) {
  const std::string subject = path.string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(subject, fs::exists(path, ec) ? "not a regular file" : "file not found");
  const std::uintmax_t fileSize = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(subject, std::string("cannot open: ") + std::strerror(errno));
  const std::string magic = pfmToken(in, subject);
  if (magic != "Pf" && magic != "PF") throw Error(subject, "not a PFM file (magic '" + magic + "')");
  const int channels = magic == "PF" ? 3 : 1;
  long width = 0, height = 0;
  double scale = 0;
  try {
    width = std::stol(pfmToken(in, subject));
    height = std::stol(pfmToken(in, subject));
    scale = std::stod(pfmToken(in, subject));
  } catch (const std::logic_error&) {
    throw Error(subject, "not a PFM file (bad size or scale)");
  }
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535 || scale == 0 || !std::isfinite(scale))
    throw Error(subject, "not a PFM file (size " + std::to_string(width) + "x" + std::to_string(height) + ")");
  // The header ends with exactly one whitespace byte, already consumed by pfmToken.
  const std::uintmax_t bytes = static_cast<std::uintmax_t>(width) * height * channels * 4;
  const std::uintmax_t offset = static_cast<std::uintmax_t>(in.tellg());
  if (ec || fileSize < offset + bytes)
    throw Error(subject, "truncated PFM file: " + std::to_string(fileSize) + " bytes, need " +
                             std::to_string(offset + bytes));
  cv::Mat raw(static_cast<int>(height), static_cast<int>(width), CV_32FC(channels));
  in.read(reinterpret_cast<char*>(raw.data), static_cast<std::streamsize>(bytes));
  if (!in) throw Error(subject, "truncated PFM file");
  const bool littleEndian = scale < 0;
  const std::uint16_t probe = 1;
  const bool hostLittle = *reinterpret_cast<const std::uint8_t*>(&probe) == 1;
  if (littleEndian != hostLittle) {
    auto* p = raw.ptr<std::uint8_t>();
    for (std::uintmax_t i = 0; i < bytes; i += 4) {
      std::swap(p[i], p[i + 3]);
      std::swap(p[i + 1], p[i + 2]);
    }
  }
  cv::Mat first;
  if (channels == 1) first = raw;
  else cv::extractChannel(raw, first, 0);
  cv::Mat top;
  cv::flip(first, top, 0);  // PFM stores the bottom row first
  return top;
}

cv::Mat readDisparity(const fs::path& path, double scale, std::optional<double> invalid) {
  const std::string subject = path.string();
  if (!std::isfinite(scale) || scale < 0) throw Error(subject, "disparity scale must be >= 0 (0 = the format's default)");
  cv::Mat stored;
  if (hasPfmExtension(path)) {
    stored = readPfm(path);
  } else {
    const cv::Mat decoded = readImageFile(path);
    stored = detail::toSingleChannel(decoded, subject);
  }
  double s = scale;
  switch (stored.depth()) {
    case CV_32F:
      if (s == 0) s = 1;
      break;
    case CV_16U:
      if (s == 0) s = 256;  // KITTI
      break;
    case CV_8U:
      if (s == 0)
        throw Error(subject, "8-bit disparity needs its scale s (disparity = value / s; Middlebury: tsukuba 16, "
                             "venus 8, teddy and cones 4, 2005 third-size scenes 3)");
      break;
    default:
      throw Error(subject, detail::depthName(stored.depth()) + " disparity is not supported (8-bit, 16-bit or float)");
  }
  cv::Mat values;
  stored.convertTo(values, CV_32F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(values.size(), CV_32FC1);
  for (int y = 0; y < values.rows; ++y) {
    const float* in = values.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < values.cols; ++x) {
      const float v = in[x];
      const bool unknown = !std::isfinite(v) || (invalid && double(v) == *invalid);
      const float d = unknown ? nan : static_cast<float>(v / s);
      o[x] = (unknown || !(d > 0)) ? nan : d;
    }
  }
  return out;
}

cv::Mat readMask(const fs::path& path) {
  const std::string subject = path.string();
  readImageFile(path);  // existence, structure and decodability checks with their messages
  // Grey decoding maps palette indices (Middlebury's palette BMPs, Cones' 1-bit PNG) to grey.
  cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (grey.empty()) throw Error(subject, "cannot decode the mask");
  cv::Mat mask;
  cv::compare(grey, 0, mask, cv::CMP_GT);
  return mask;
}

}  // namespace sylva::io
