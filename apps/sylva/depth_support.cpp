// Shared pieces of the depth commands (depth_support.hpp).
#include "depth_support.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/disparity_io.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::cli {

namespace {

std::string matSizeText(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

// A library error about "left" / "right" / "image" / "disparity" restated about the file.
[[noreturn]] void rethrowAbout(const Error& e, const std::map<std::string, std::string>& files) {
  if (const auto f = files.find(e.subject()); f != files.end()) throw Error(f->second, e.problem());
  throw;
}

}  // namespace

StereoViews readStereoViews(const StereoPairFiles& files) {
  StereoViews v{io::readImageFile(files.left), io::readImageFile(files.right)};
  if (v.left.size() != v.right.size())
    throw Error(files.right, "size " + matSizeText(v.right) + " differs from the left view's " + matSizeText(v.left) +
                                 " (" + files.left + "): a rectified pair has views of one size");
  return v;
}

void addMatcherOptions(CLI::App& cmd, MatcherOptions& o, bool withMatcherChoice) {
  if (withMatcherChoice)
    cmd.add_option("--matcher", o.matcher, "Stereo matcher for the raw disparity: bm (StereoBM) or sgbm (StereoSGBM)")
        ->capture_default_str();
  cmd.add_option("--num-disparities", o.numDisparities, "Disparity search range in pixels (multiple of 16)")
      ->capture_default_str();
  cmd.add_option("--block-size", o.blockSize, "Matching window, odd (0 = BM 15, SGBM 5)")->capture_default_str();
}

depth::MatcherKind matcherKind(const std::string& name) {
  if (name == "bm") return depth::MatcherKind::Bm;
  if (name == "sgbm") return depth::MatcherKind::Sgbm;
  throw Error("--matcher", "unknown matcher '" + name + "' (known: bm, sgbm)");
}

depth::StereoMatchParams matchParams(const MatcherOptions& o, depth::MatcherKind kind, bool wls) {
  depth::StereoMatchParams p;
  p.matcher = kind;
  p.numDisparities = o.numDisparities;
  p.blockSize = o.blockSize;
  p.wls = wls;
  try {
    p.validate();
  } catch (const Error& e) {
    if (e.subject() == "stereo.numDisparities") throw Error("--num-disparities", e.problem());
    if (e.subject() == "stereo.blockSize") throw Error("--block-size", e.problem());
    throw;
  }
  return p;
}

StereoViews resizedViews(const StereoViews& views, double scale, const StereoPairFiles& files) {
  const cv::Size size(static_cast<int>(std::lround(views.left.cols * scale)),
                      static_cast<int>(std::lround(views.left.rows * scale)));
  if (size.width < 16 || size.height < 16)
    throw Error(files.left, "--scale " + std::to_string(scale) + " leaves " + std::to_string(size.width) + "x" +
                                std::to_string(size.height) + " pixels of " + matSizeText(views.left) +
                                ": too small to match");
  StereoViews out;
  cv::resize(views.left, out.left, size, 0, 0, cv::INTER_AREA);
  cv::resize(views.right, out.right, size, 0, 0, cv::INTER_AREA);
  return out;
}

depth::StereoMatch matchFiles(const StereoViews& views, const StereoPairFiles& files,
                              const depth::StereoMatchParams& params) {
  try {
    return depth::matchStereo(views.left, views.right, params);
  } catch (const Error& e) {
    rethrowAbout(e, {{"left", files.left}, {"right", files.right}, {"image", files.left}});
  }
}

depth::PlaneFitParams correctorParams(const std::string& paramsFile, const std::vector<std::string>& sets) {
  depth::PlaneFitParams p;
  if (!paramsFile.empty()) {
    std::ifstream in(paramsFile);
    if (!in) throw Error(paramsFile, "cannot open the parameter file");
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text.str());
    } catch (const nlohmann::json::exception& e) {
      throw Error(paramsFile, std::string("not valid JSON: ") + e.what());
    }
    try {
      p.readJson(j.contains("depth") ? j["depth"] : j);
    } catch (const Error& e) {
      throw Error(paramsFile, e.subject() + ": " + e.problem());
    }
  }
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--set", "expected key=value, got '" + s + "'");
    std::string key = s.substr(0, eq);
    if (key.rfind("depth.", 0) == 0) key = key.substr(6);
    try {
      p.applyOverride(key, s.substr(eq + 1));
    } catch (const Error& e) {
      throw Error("--set", e.subject() + ": " + e.problem());
    }
  }
  try {
    p.validate();
  } catch (const Error& e) {
    throw Error("--set", e.subject() + ": " + e.problem());
  }
  return p;
}

depth::PlaneFitResult correctFiles(const depth::PlaneFitCorrector& corrector, const cv::Mat& image,
                                   const cv::Mat& disparity, const std::string& imageFile,
                                   const std::string& disparityFile) {
  try {
    return corrector.correct(depth::toGuideColour(image), disparity);
  } catch (const Error& e) {
    rethrowAbout(e, {{"image", imageFile}, {"disparity", disparityFile}});
  }
}

Segmentation evaluationFacets(const cv::Mat& image) {
  return segmentation::segmentImage(depth::toGuideColour(image), segmentation::ImageParams{});
}

std::vector<std::pair<std::string, cv::Mat>> baselineDisparities(const StereoViews& views,
                                                                 const StereoPairFiles& files,
                                                                 const MatcherOptions& o,
                                                                 const depth::PlaneFitCorrector* corrector) {
  std::vector<std::pair<std::string, cv::Mat>> out;
  for (depth::MatcherKind kind : {depth::MatcherKind::Bm, depth::MatcherKind::Sgbm}) {
    const std::string name = depth::matcherName(kind);
    const depth::StereoMatch raw = matchFiles(views, files, matchParams(o, kind, false));
    out.emplace_back(name, raw.disparity);
    out.emplace_back(name + "_wls", matchFiles(views, files, matchParams(o, kind, true)).disparity);
    if (corrector)
      out.emplace_back(name + "_corrected",
                       correctFiles(*corrector, views.left, raw.disparity, files.left, name + " disparity").disparity);
  }
  return out;
}

cv::Mat nonOccludedMask(const std::string& mask, const std::string& occluded, cv::Size size) {
  const std::string& file = mask.empty() ? occluded : mask;
  if (file.empty()) return {};
  cv::Mat m = io::readMask(file);
  if (m.size() != size) throw Error(file, "mask size " + matSizeText(m) + " differs from the truth's");
  if (mask.empty()) cv::bitwise_not(m, m);
  return m;
}

cv::Mat disparityPicture(const cv::Mat& disparity, double maxDisparity, const std::string& unit) {
  const double hi = maxDisparity > 0 ? maxDisparity : 1.0;
  return withColourBar(colourMap(disparity, 0.0, hi), 0.0, hi, unit);
}

cv::Mat beforeAfterPicture(const cv::Mat& before, const cv::Mat& after, double maxDisparity, const std::string& unit) {
  const double hi = maxDisparity > 0 ? maxDisparity : 1.0;
  const int gap = 4;
  cv::Mat pair(before.rows, before.cols * 2 + gap, CV_8UC3, cv::Scalar::all(255));
  colourMap(before, 0.0, hi).copyTo(pair(cv::Rect(0, 0, before.cols, before.rows)));
  colourMap(after, 0.0, hi).copyTo(pair(cv::Rect(before.cols + gap, 0, after.cols, after.rows)));
  return withColourBar(pair, 0.0, hi, unit + ": input | corrected (black = unknown)");
}

cv::Mat facetKindPicture(const cv::Mat& image, const depth::PlaneFitResult& r) {
  cv::Mat grey, base;
  cv::cvtColor(depth::toGuideColour(image), grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, base, cv::COLOR_GRAY2BGR);
  const cv::Vec3b kindColour[3] = {{60, 200, 60}, {230, 120, 40}, {40, 40, 230}};  // BGR
  const cv::Mat& labels = r.facets.labels;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const int* below = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    cv::Vec3b* o = base.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] < 0) continue;
      const cv::Vec3b c = kindColour[static_cast<int>(r.facet[static_cast<std::size_t>(l[x])].kind)];
      const bool border = (x + 1 < labels.cols && l[x + 1] != l[x]) || (below && below[x] != l[x]);
      for (int k = 0; k < 3; ++k)
        o[x][k] = border ? static_cast<uchar>(c[k] / 3) : static_cast<uchar>((o[x][k] + 2 * c[k]) / 3);
    }
  }
  return withLegend(base, {"textured", "uniform", "rejected"},
                    {kindColour[0], kindColour[1], kindColour[2]});
}

}  // namespace sylva::cli
