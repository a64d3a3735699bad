#include "sylva/io/band_layout.hpp"

#include <cstdio>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <deque>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "image_detail.hpp"
#include "sylva/core/error.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

namespace detail {

std::string depthName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit";
    case CV_8S: return "signed 8-bit";
    case CV_16U: return "16-bit";
    case CV_16S: return "signed 16-bit";
    case CV_32S: return "signed 32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "unknown-depth";
  }
}

std::string sizeText(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

cv::Mat toSingleChannel(const cv::Mat& decoded, const std::string& subject) {
  if (decoded.channels() == 1) return decoded;
  if (decoded.channels() == 3) {
    cv::Mat planes[3];
    cv::split(decoded, planes);
    // A grey image written as RGB is accepted; a real colour image in a one-band slot is a
    // mistake we refuse rather than silently reading its blue channel.
    if (cv::countNonZero(planes[0] != planes[1]) == 0 && cv::countNonZero(planes[0] != planes[2]) == 0)
      return planes[0];
    throw Error(subject,
                "expected a single-band image, found 3 channels that differ (a colour image)");
  }
  throw Error(subject, "expected a single-band image, found " + std::to_string(decoded.channels()) +
                           " channels");
}

}  // namespace detail

namespace {

using detail::depthName;
using detail::sizeText;

void validateLayout(const BandLayout& l) {
  const std::string subject = "layout '" + l.name + "'";
  if (l.name.empty()) throw Error("layout", "layout name must not be empty");
  if (l.slots.empty()) throw Error(subject, "layout needs at least one file slot");
  if (l.slotChannels.size() != l.slots.size())
    throw Error(subject, "slotChannels has " + std::to_string(l.slotChannels.size()) +
                             " entries for " + std::to_string(l.slots.size()) + " slots");
  for (int c : l.slotChannels)
    if (c != 1 && c != 3 && c != 4)
      throw Error(subject, "slot channel count must be 1, 3 or 4, got " + std::to_string(c));
  if (l.sources.empty()) throw Error(subject, "layout provides no bands");
  for (const auto& [band, src] : l.sources) {
    if (src.slot < 0 || src.slot >= static_cast<int>(l.slots.size()))
      throw Error(subject, std::string(bandName(band)) + " refers to slot " +
                               std::to_string(src.slot) + " which does not exist");
    if (src.channel < 0 || src.channel >= l.slotChannels[static_cast<size_t>(src.slot)])
      throw Error(subject, std::string(bandName(band)) + " refers to channel " +
                               std::to_string(src.channel) + " of a " +
                               std::to_string(l.slotChannels[static_cast<size_t>(src.slot)]) +
                               "-channel slot");
  }
}

std::deque<BandLayout> builtInLayouts() {
  // OpenCV decodes colour files as B,G,R(,A): channel 0 = blue, 1 = green, 2 = red, 3 = fourth.
  std::deque<BandLayout> l;
  l.push_back({"cwfid",
               "CWFID false-colour composite: channels 0 and 2 = red (identical), channel 1 = NIR",
               {"image"},
               {3},
               {{Band::Red, {0, 2}}, {Band::Nir, {0, 1}}},
               {{0, 0, 2}}});
  l.push_back({"rgbn",
               "one 4-channel file (8/16-bit PNG or TIFF): red, green, blue, NIR in the 4th channel",
               {"rgbn"},
               {4},
               {{Band::Red, {0, 2}}, {Band::Green, {0, 1}}, {Band::Blue, {0, 0}}, {Band::Nir, {0, 3}}},
               {}});
  l.push_back({"rgb+nir",
               "an RGB file plus a single-band NIR file",
               {"rgb", "nir"},
               {3, 1},
               {{Band::Red, {0, 2}}, {Band::Green, {0, 1}}, {Band::Blue, {0, 0}}, {Band::Nir, {1, 0}}},
               {}});
  l.push_back({"rgb",
               "one RGB file, no NIR (RGB-only indices)",
               {"rgb"},
               {3},
               {{Band::Red, {0, 2}}, {Band::Green, {0, 1}}, {Band::Blue, {0, 0}}},
               {}});
  l.push_back({"red+nir",
               "a single-band red file plus a single-band NIR file",
               {"red", "nir"},
               {1, 1},
               {{Band::Red, {0, 0}}, {Band::Nir, {1, 0}}},
               {}});
  l.push_back({"nir", "one single-band NIR file", {"nir"}, {1}, {{Band::Nir, {0, 0}}}, {}});
  for (const BandLayout& layout : l) validateLayout(layout);
  return l;
}

// Registration order is kept so that messages and `--help` list the built-ins first; a deque keeps
// references returned by findLayout() valid when layouts are added later.
std::deque<BandLayout>& registry() {
  static std::deque<BandLayout> layouts = builtInLayouts();
  return layouts;
}

std::string knownList() {
  std::string known;
  for (const BandLayout& l : registry()) known += (known.empty() ? "" : ", ") + l.name;
  return known;
}

}  // namespace

const BandLayout& findLayout(std::string_view name) {
  for (const BandLayout& l : registry())
    if (l.name == name) return l;
  throw Error("layout", "unknown layout '" + std::string(name) + "' (known: " + knownList() + ")");
}

std::vector<std::string> layoutNames() {
  std::vector<std::string> names;
  for (const BandLayout& l : registry()) names.push_back(l.name);
  return names;
}

void registerLayout(BandLayout layout) {
  validateLayout(layout);
  for (BandLayout& l : registry()) {
    if (l.name == layout.name) {
      l = std::move(layout);
      return;
    }
  }
  registry().push_back(std::move(layout));
}


namespace {

// The duplicate-channel check of readImage (band_layout.hpp): mean |a - b| <= 1 % of full scale
// and <= 1 % of the pixels off by more than 5 % (JPEG noise passes, a colour photo does not).
void checkDuplicates(const BandLayout& layout, const std::vector<cv::Mat>& decoded,
                     const std::vector<fs::path>& files, double sourceMax) {
  for (const DuplicateChannels& d : layout.duplicates) {
    const cv::Mat& m = decoded[static_cast<size_t>(d.slot)];
    if (m.channels() <= std::max(d.first, d.second)) continue;
    cv::Mat a, b, diff;
    cv::extractChannel(m, a, d.first);
    cv::extractChannel(m, b, d.second);
    a.convertTo(a, CV_32F, 1.0 / sourceMax);
    b.convertTo(b, CV_32F, 1.0 / sourceMax);
    cv::absdiff(a, b, diff);
    const double mean = cv::mean(diff)[0];
    const double far = static_cast<double>(cv::countNonZero(diff > 0.05)) / static_cast<double>(diff.total());
    if (mean <= 0.01 && far <= 0.01) continue;
    char stats[96];
    std::snprintf(stats, sizeof stats, "mean |difference| %.1f %% of full scale, %.0f %% of pixels off by > 5 %%",
                  100.0 * mean, 100.0 * far);
    throw Error(files[static_cast<size_t>(d.slot)].string(),
                "channels " + std::to_string(d.first) + " and " + std::to_string(d.second) + " differ (" + stats +
                    "): not the " + layout.name + " layout, which stores one band in both; a colour file fits "
                    "--layout rgb (or rgb+nir with its NIR file)");
  }
}

}  // namespace

MultispectralImage readImage(const BandLayout& layout, const std::vector<fs::path>& files) {
  if (files.size() != layout.slots.size()) {
    std::string slotList;
    for (const std::string& s : layout.slots) slotList += (slotList.empty() ? "" : ", ") + s;
    throw Error("layout '" + layout.name + "'",
                "expected " + std::to_string(layout.slots.size()) + " file(s) (" + slotList +
                    "), got " + std::to_string(files.size()));
  }
  std::vector<cv::Mat> decoded(files.size());
  double sourceMax = 0.0;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string subject = files[i].string();
    cv::Mat m = readImageFile(files[i]);
    const int depth = m.depth();
    if (depth != CV_8U && depth != CV_16U && depth != CV_32F)
      throw Error(subject, "unsupported pixel depth " + depthName(depth) +
                               " (expected 8-bit, 16-bit or 32-bit float)");
    if (i > 0) {
      if (m.size() != decoded[0].size())
        throw Error(subject, "size " + sizeText(m.size()) + " differs from " +
                                 sizeText(decoded[0].size()) + " of " + files[0].string());
      if (depth != decoded[0].depth())
        throw Error(subject, "pixel depth " + depthName(depth) + " differs from " +
                                 depthName(decoded[0].depth()) + " of " + files[0].string());
    } else {
      sourceMax = depth == CV_8U ? 255.0 : depth == CV_16U ? 65535.0 : 1.0;
    }
    const int want = layout.slotChannels[i];
    if (want == 1) {
      m = detail::toSingleChannel(m, subject);
    } else if (m.channels() != want) {
      throw Error(subject, "expected " + std::to_string(want) + " channels for slot '" +
                               layout.slots[i] + "' of layout '" + layout.name + "', found " +
                               std::to_string(m.channels()));
    }
    decoded[i] = m;
  }
  checkDuplicates(layout, decoded, files, sourceMax);

  MultispectralImage image(decoded[0].size(), sourceMax);
  for (const auto& [band, src] : layout.sources) {
    const cv::Mat& m = decoded[static_cast<size_t>(src.slot)];
    cv::Mat plane;
    if (m.channels() == 1)
      plane = m;
    else
      cv::extractChannel(m, plane, src.channel);
    image.setBand(band, plane);
  }
  return image;
}

}  // namespace sylva::io
