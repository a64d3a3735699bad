// Contract: include/sylva/vegetation/multicam_classifier.hpp.
#include "sylva/vegetation/multicam_classifier.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/ml/svm.hpp"
#include "sylva/spectral/indices.hpp"

namespace sylva::vegetation {

const char* multiCamMethodName(MultiCamMethod m) noexcept {
  switch (m) {
    case MultiCamMethod::Regions: return "regions";
    case MultiCamMethod::PixelSvm: return "pixel-svm";
    case MultiCamMethod::NdviThreshold: return "ndvi";
    case MultiCamMethod::MndviThreshold: return "mndvi";
  }
  return "regions";
}

MultiCamMethod parseMultiCamMethod(const std::string& name) {
  for (MultiCamMethod m : {MultiCamMethod::Regions, MultiCamMethod::PixelSvm, MultiCamMethod::NdviThreshold,
                           MultiCamMethod::MndviThreshold})
    if (name == multiCamMethodName(m)) return m;
  throw Error("multicam.method", "unknown method '" + name + "' (known: regions, pixel-svm, ndvi, mndvi)");
}

std::vector<std::string> multiCamPresetNames() {
  return {"spatial", "spatial-utexf", "spatial-utexf-hq", "spatial-utexf-hi"};
}

MultiCamFeatureSet MultiCamFeatureSet::preset(const std::string& name) {
  MultiCamFeatureSet f;
  f.uTexf = f.hi = f.hq = false;
  if (name == "spatial") return f;
  f.uTexf = true;
  if (name == "spatial-utexf") return f;
  if (name == "spatial-utexf-hq") {
    f.hq = true;
    return f;
  }
  if (name == "spatial-utexf-hi") {
    f.hi = true;
    return f;
  }
  throw Error("multicam.preset",
              "unknown preset '" + name + "' (known: spatial, spatial-utexf, spatial-utexf-hq, spatial-utexf-hi)");
}

MultiCamFeatureSet MultiCamFeatureSet::parse(const std::string& list) {
  for (const std::string& p : multiCamPresetNames())
    if (list == p) return preset(p);
  MultiCamFeatureSet f;
  f.ndvi = f.brightness = f.sSmooth = f.pNoise = f.uTexf = f.hi = f.hq = false;
  std::stringstream ss(list);
  int count = 0;
  for (std::string item; std::getline(ss, item, ',');) {
    bool* flag = item == "ndvi"         ? &f.ndvi
                 : item == "brightness" ? &f.brightness
                 : item == "ssmooth"    ? &f.sSmooth
                 : item == "pnoise"     ? &f.pNoise
                 : item == "utexf"      ? &f.uTexf
                 : item == "hi"         ? &f.hi
                 : item == "hq"         ? &f.hq
                                        : nullptr;
    if (flag == nullptr)
      throw Error("multicam.features", "unknown feature '" + item +
                                           "' (known: ndvi, brightness, ssmooth, pnoise, utexf, hi, hq, or a preset)");
    *flag = true;
    ++count;
  }
  if (count == 0) throw Error("multicam.features", "no feature selected");
  return f;
}

std::vector<std::string> MultiCamFeatureSet::columnNames() const {
  std::vector<std::string> n;
  if (ndvi) n.push_back("ndvi");
  if (brightness) n.push_back("brightness");
  if (sSmooth) n.push_back("s_smooth");
  if (pNoise) n.push_back("p_noise");
  if (uTexf) n.push_back("u_texf");
  if (hi)
    for (const char* c : {"hi_green", "hi_yellow", "hi_orange"}) n.push_back(c);
  if (hq)
    for (const char* c : {"hq_green", "hq_yellow", "hq_orange"}) n.push_back(c);
  return n;
}

std::string MultiCamFeatureSet::toString() const {
  std::string s;
  const std::pair<bool, const char*> items[] = {{ndvi, "ndvi"},   {brightness, "brightness"}, {sSmooth, "ssmooth"},
                                                {pNoise, "pnoise"}, {uTexf, "utexf"},         {hi, "hi"},
                                                {hq, "hq"}};
  for (const auto& [on, name] : items)
    if (on) s += (s.empty() ? "" : ",") + std::string(name);
  return s;
}

const ParamTable<MultiCamParams>& MultiCamParams::table() {
  using P = MultiCamParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice("method", &P::method,
                  {{"regions", MultiCamMethod::Regions},
                   {"pixel-svm", MultiCamMethod::PixelSvm},
                   {"ndvi", MultiCamMethod::NdviThreshold},
                   {"mndvi", MultiCamMethod::MndviThreshold}},
                  "ch. 5 region SVM, or the ch. 3 baselines: per-pixel SVM, NDVI / MNDVI threshold")
          .custom(
              "features", "list or preset", "region features (ndvi,brightness,ssmooth,pnoise,utexf,hi,hq)",
              [](const P& p) { return nlohmann::json(p.features.toString()); },
              [](P& p, const nlohmann::json& j, const std::string& subject) {
                if (!j.is_string()) throw Error(subject, "expected a feature list string");
                p.features = MultiCamFeatureSet::parse(j.get<std::string>());
              },
              [](P& p, std::string_view text, const std::string&) { p.features = MultiCamFeatureSet::parse(std::string(text)); },
              [](const P& p, const std::string& subject) {
                if (p.features.columnNames().empty()) throw Error(subject, "no feature selected");
              })
          .nested("extraction", &P::extraction, MultiCamFeatureParams::table())
          .integer("maxTrainingRegions", &P::maxTrainingRegions, Bounds{10, 1e7}, "regions kept for training")
          .integer("pixelsPerFrame", &P::pixelsPerFrame, Bounds{10, 1e6}, "pixel baselines: training pixels per frame")
          .nested("grid", &P::grid, ml::GridSearchParams::table());
  return t;
}

void MultiCamParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

namespace {

constexpr float kMultiCamNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int kLutLevels = 32;
constexpr int kModels = 3;  // green, yellow, orange

// 0 green, 1 yellow, 2 orange, from the hue (degrees) of a mean colour.
int colourGroup(double r, double g, double b) {
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  if (mx <= mn) return 0;
  double h;
  if (mx == r) h = 60.0 * std::fmod((g - b) / (mx - mn), 6.0);
  else if (mx == g) h = 60.0 * ((b - r) / (mx - mn) + 2.0);
  else h = 60.0 * ((r - g) / (mx - mn) + 4.0);
  if (h < 0) h += 360.0;
  if (h < 35.0 || h >= 300.0) return 2;
  if (h < 70.0) return 1;
  return 0;
}

// Per-pixel (NIR, red, luminance) of the ch. 3 baselines, each CV_32FC1 colour size.
struct PixelPlanes {
  cv::Mat nir, red, lum;
};
PixelPlanes pixelPlanes(const MultiCamView& v, const MultiCamFeatureParams& p) {
  PixelPlanes out;
  out.nir = nirOnColourGrid(nirReflectance(v.amplitude, v.distance, p.whiteAmplitudeAt1m), v.intrinsics);
  out.red = v.colour.normalised(Band::Red);
  const cv::Mat g = v.colour.normalised(Band::Green), b = v.colour.normalised(Band::Blue);
  out.lum = (out.red + g + b) / 3.0;
  return out;
}

void requireTruth(const MultiCamView& v) {
  if (v.vegetationTruth.empty()) throw Error(v.id, "training frame has no vegetation truth");
  if (v.vegetationTruth.size() != v.colour.size()) throw Error(v.id, "vegetation truth size differs from the image");
}

}  // namespace

namespace detail {
struct MultiCamModel {
  MultiCamParams params;
  std::vector<std::vector<float>> colourModels;  // kModels histograms
  std::vector<features::QuadraticFormDistance> quadratic;
  std::unique_ptr<ml::Classifier> svm;
  ml::GridSearchResult grid;
  std::size_t samples = 0;
  double threshold = 0;
  // Pixel SVM lookup table over [lo, hi] per axis.
  cv::Vec3f lutLo, lutHi;
  std::vector<float> lut;  // kLutLevels^3 decision values

  void buildQuadratic() {
    quadratic.clear();
    for (const auto& m : colourModels) quadratic.push_back(features::QuadraticFormDistance::fromModel(m));
  }

  cv::Mat regionRows(const MultiCamRegions& r) const {
    const MultiCamFeatureSet& f = params.features;
    const int cols = static_cast<int>(f.columnNames().size());
    cv::Mat out(r.seg.count, cols, CV_32F);
    for (int k = 0; k < r.seg.count; ++k) {
      const auto u = static_cast<std::size_t>(k);
      float* row = out.ptr<float>(k);
      int c = 0;
      if (f.ndvi) row[c++] = r.ndvi[u];
      if (f.brightness) row[c++] = r.brightness[u];
      if (f.sSmooth) row[c++] = r.sSmooth[u];
      if (f.pNoise) row[c++] = r.pNoise[u];
      if (f.uTexf) row[c++] = r.uTexf[u];
      const bool empty = r.seg.size[u] == 0;
      if (f.hi)
        for (int m = 0; m < kModels; ++m)
          row[c++] = empty ? kMultiCamNaN
                           : static_cast<float>(features::histogramIntersection(
                                 r.hsv.row(k), colourModels[static_cast<std::size_t>(m)].data(), r.hsv.bins));
      if (f.hq)
        for (int m = 0; m < kModels; ++m)
          row[c++] = empty ? kMultiCamNaN : static_cast<float>(quadratic[static_cast<std::size_t>(m)](r.hsv.row(k)));
    }
    return out;
  }

  void buildLut() {
    lut.assign(static_cast<std::size_t>(kLutLevels * kLutLevels * kLutLevels), 0.0f);
    cv::Mat q(kLutLevels * kLutLevels * kLutLevels, 3, CV_32F);
    int n = 0;
    for (int a = 0; a < kLutLevels; ++a)
      for (int b = 0; b < kLutLevels; ++b)
        for (int c = 0; c < kLutLevels; ++c, ++n) {
          const int idx[3] = {a, b, c};
          for (int d = 0; d < 3; ++d)
            q.at<float>(n, d) = lutLo[d] + (lutHi[d] - lutLo[d]) * (idx[d] + 0.5f) / kLutLevels;
        }
    const cv::Mat s = svm->predictScores(q);
    for (int i = 0; i < s.rows; ++i) lut[static_cast<std::size_t>(i)] = s.at<float>(i, 1) - s.at<float>(i, 0);
  }

  float lookup(float nir, float red, float lum) const {
    const float v[3] = {nir, red, lum};
    int idx[3];
    for (int d = 0; d < 3; ++d) {
      const float span = lutHi[d] - lutLo[d];
      const int i = span > 0 ? static_cast<int>((v[d] - lutLo[d]) / span * kLutLevels) : 0;
      idx[d] = std::clamp(i, 0, kLutLevels - 1);
    }
    return lut[static_cast<std::size_t>((idx[0] * kLutLevels + idx[1]) * kLutLevels + idx[2])];
  }
};
}  // namespace detail

namespace {

ml::SvmParams weightedSvm(const std::vector<int>& labels) {
  double pos = 0;
  for (int l : labels) pos += l;
  const double n = static_cast<double>(labels.size());
  if (pos == 0 || pos == n) throw Error("multicam", "the training data hold only one class");
  ml::SvmParams p;
  p.classWeights = {n / (2.0 * (n - pos)), n / (2.0 * pos)};
  return p;
}

void fitSvm(detail::MultiCamModel& m, ml::TrainingSet& data) {
  data.classNames = {"other", "vegetation"};
  ml::SvmParams base = weightedSvm(data.labels);
  m.grid = ml::gridSearchSvm(data, base, m.params.grid);
  base.C = m.grid.bestC;
  base.gamma = m.grid.bestGamma;
  auto svm = std::make_unique<ml::SvmClassifier>(base);
  svm->train(data);
  m.svm = std::move(svm);
  m.samples = data.size();
}

void trainRegions(detail::MultiCamModel& m, const std::vector<MultiCamView>& views) {
  const MultiCamParams& p = m.params;
  std::vector<MultiCamRegions> regions;
  std::vector<int> labels;
  std::vector<std::vector<std::vector<float>>> groups(kModels);
  std::vector<std::vector<float>> allVeg;
  for (const MultiCamView& v : views) {
    requireTruth(v);
    regions.push_back(multiCamRegions(v, p.extraction, p.features.uTexf));
    const MultiCamRegions& r = regions.back();
    const std::vector<int> l = majorityLabels(r.seg, v.vegetationTruth);
    labels.insert(labels.end(), l.begin(), l.end());
    for (int k = 0; k < r.seg.count; ++k) {
      if (l[static_cast<std::size_t>(k)] != 1 || r.seg.size[static_cast<std::size_t>(k)] == 0) continue;
      const cv::Vec4f mean = r.seg.mean[static_cast<std::size_t>(k)];
      groups[static_cast<std::size_t>(colourGroup(mean[0], mean[1], mean[2]))].push_back(r.hsv.histogram(k));
      allVeg.push_back(r.hsv.histogram(k));
    }
  }
  if (allVeg.empty()) throw Error("multicam", "the training frames hold no vegetation region");
  const std::vector<float> all = features::histogramModel(allVeg);
  m.colourModels.clear();
  for (const auto& g : groups) m.colourModels.push_back(g.empty() ? all : features::histogramModel(g));
  m.buildQuadratic();
  std::vector<cv::Mat> rows;
  for (const MultiCamRegions& r : regions) rows.push_back(m.regionRows(r));
  cv::Mat features;
  cv::vconcat(rows, features);
  // Deterministic stride subsample to bound the grid-search cost.
  const int n = features.rows;
  const int keep = std::min(n, p.maxTrainingRegions);
  ml::TrainingSet data;
  data.featureNames = p.features.columnNames();
  data.features.create(keep, features.cols, CV_32F);
  for (int i = 0; i < keep; ++i) {
    const int src = static_cast<int>(static_cast<long long>(i) * n / keep);
    features.row(src).copyTo(data.features.row(i));
    data.labels.push_back(labels[static_cast<std::size_t>(src)]);
  }
  fitSvm(m, data);
}

// Training pixels of the baselines: a deterministic stride over each frame's pixels.
struct PixelSamples {
  std::vector<cv::Vec3f> x;  // nir, red, lum
  std::vector<int> y;
};
PixelSamples pixelSamples(const std::vector<MultiCamView>& views, const MultiCamParams& p) {
  PixelSamples s;
  for (const MultiCamView& v : views) {
    requireTruth(v);
    const PixelPlanes pl = pixelPlanes(v, p.extraction);
    const int total = pl.red.rows * pl.red.cols;
    const int step = std::max(1, total / p.pixelsPerFrame);
    for (int i = step / 2; i < total; i += step) {
      const int y = i / pl.red.cols, x = i % pl.red.cols;
      s.x.emplace_back(pl.nir.at<float>(y, x), pl.red.at<float>(y, x), pl.lum.at<float>(y, x));
      s.y.push_back(v.vegetationTruth.at<std::uint8_t>(y, x) != 0 ? 1 : 0);
    }
  }
  return s;
}

float ndviOf(float nir, float red) { return nir + red > 0 ? (nir - red) / (nir + red) : kMultiCamNaN; }
float mndviOf(float nir, float red) {
  cv::Mat n(1, 1, CV_32F, cv::Scalar(std::min(nir, 1.0f) * 255.0f)), r(1, 1, CV_32F, cv::Scalar(red * 255.0f)), o;
  spectral::mndvi(n, r, o);
  return o.at<float>(0, 0);
}

cv::Mat indexImage(const PixelPlanes& pl, MultiCamMethod method) {
  cv::Mat out;
  if (method == MultiCamMethod::NdviThreshold) {
    spectral::ndvi(pl.nir, pl.red, out);
  } else {
    cv::Mat nirDn = cv::min(pl.nir, 1.0) * 255.0, redDn = pl.red * 255.0;
    spectral::mndvi(nirDn, redDn, out);
  }
  return out;
}

// The threshold that maximises balanced accuracy of (index >= t) over the samples.
double bestThreshold(const std::vector<float>& index, const std::vector<int>& y) {
  std::vector<float> sorted;
  for (float v : index)
    if (std::isfinite(v)) sorted.push_back(v);
  if (sorted.empty()) throw Error("multicam", "no finite index value in the training pixels");
  std::sort(sorted.begin(), sorted.end());
  double pos = 0;
  for (int l : y) pos += l;
  const double neg = static_cast<double>(y.size()) - pos;
  double best = -1, bestT = sorted.front();
  for (int q = 0; q < 200; ++q) {
    const float t = sorted[static_cast<std::size_t>((q + 0.5) / 200.0 * static_cast<double>(sorted.size()))];
    double tp = 0, tn = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      const bool v = std::isfinite(index[i]) && index[i] >= t;
      tp += v && y[i] == 1;
      tn += !v && y[i] == 0;
    }
    const double ba = 0.5 * (pos > 0 ? tp / pos : 0) + 0.5 * (neg > 0 ? tn / neg : 0);
    if (ba > best) {
      best = ba;
      bestT = t;
    }
  }
  return bestT;
}

void trainPixels(detail::MultiCamModel& m, const std::vector<MultiCamView>& views) {
  const PixelSamples s = pixelSamples(views, m.params);
  if (m.params.method == MultiCamMethod::PixelSvm) {
    ml::TrainingSet data;
    data.featureNames = {"nir", "red", "luminance"};
    data.features.create(static_cast<int>(s.x.size()), 3, CV_32F);
    m.lutLo = cv::Vec3f(1e30f, 1e30f, 1e30f);
    m.lutHi = cv::Vec3f(-1e30f, -1e30f, -1e30f);
    for (std::size_t i = 0; i < s.x.size(); ++i)
      for (int d = 0; d < 3; ++d) {
        data.features.at<float>(static_cast<int>(i), d) = s.x[i][d];
        m.lutLo[d] = std::min(m.lutLo[d], s.x[i][d]);
        m.lutHi[d] = std::max(m.lutHi[d], s.x[i][d]);
      }
    data.labels = s.y;
    fitSvm(m, data);
    m.buildLut();
    return;
  }
  std::vector<float> index;
  for (const cv::Vec3f& x : s.x)
    index.push_back(m.params.method == MultiCamMethod::NdviThreshold ? ndviOf(x[0], x[1]) : mndviOf(x[0], x[1]));
  m.threshold = bestThreshold(index, s.y);
  m.samples = s.y.size();
}

// Coloured points of the PMD grid (mean BGR of the block) with their class.
void attachPoints(const MultiCamView& v, const calibration::MultiCamPoints& pts, MultiCamResult& out) {
  const calibration::MultiCamIntrinsics& in = v.intrinsics;
  out.points = pts.points;
  out.pointColours = cv::Mat::zeros(in.pmdSize, CV_8UC3);
  out.pointClasses = cv::Mat::zeros(in.pmdSize, CV_8UC1);
  const double scale = 255.0 / v.colour.sourceMax();
  for (int j = 0; j < in.pmdSize.height; ++j)
    for (int i = 0; i < in.pmdSize.width; ++i) {
      const cv::Rect b = in.pmdBlock(i, j);
      const cv::Scalar bgr(cv::mean(v.colour.band(Band::Blue)(b))[0], cv::mean(v.colour.band(Band::Green)(b))[0],
                           cv::mean(v.colour.band(Band::Red)(b))[0]);
      out.pointColours.at<cv::Vec3b>(j, i) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(bgr[0] * scale),
                                                       cv::saturate_cast<std::uint8_t>(bgr[1] * scale),
                                                       cv::saturate_cast<std::uint8_t>(bgr[2] * scale));
      if (!std::isfinite(pts.points.at<cv::Vec3f>(j, i)[0])) continue;
      const double veg = cv::mean(out.mask(b))[0];
      out.pointClasses.at<std::uint8_t>(j, i) = veg > 127.5 ? 2 : 1;
    }
}

}  // namespace

MultiCamClassifier MultiCamClassifier::train(const std::vector<MultiCamView>& views, const MultiCamParams& params) {
  params.validate();
  if (views.empty()) throw Error("multicam", "no training frames");
  auto m = std::make_unique<detail::MultiCamModel>();
  m->params = params;
  if (params.method == MultiCamMethod::Regions)
    trainRegions(*m, views);
  else
    trainPixels(*m, views);
  return MultiCamClassifier(std::move(m));
}

MultiCamResult MultiCamClassifier::classify(const MultiCamView& view) const {
  const auto start = std::chrono::steady_clock::now();
  const detail::MultiCamModel& m = *model_;
  const MultiCamParams& p = m.params;
  MultiCamResult out;
  const cv::Size size = view.colour.size();
  out.mask = cv::Mat::zeros(size, CV_8UC1);
  out.score = cv::Mat(size, CV_32FC1, cv::Scalar(kMultiCamNaN));
  calibration::MultiCamPoints pts;
  if (p.method == MultiCamMethod::Regions) {
    const MultiCamRegions r = multiCamRegions(view, p.extraction, p.features.uTexf, &out.timings);
    auto t0 = std::chrono::steady_clock::now();
    const cv::Mat rows = m.regionRows(r);
    std::vector<int> cls;
    cv::Mat scores;
    if (rows.rows > 0) {
      scores = m.svm->predictScores(rows);
      cls = m.svm->decide(scores);
    }
    for (int y = 0; y < size.height; ++y) {
      const int* l = r.seg.labels.ptr<int>(y);
      std::uint8_t* mk = out.mask.ptr<std::uint8_t>(y);
      float* s = out.score.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        if (l[x] < 0) continue;
        mk[x] = cls[static_cast<std::size_t>(l[x])] == 1 ? 255 : 0;
        s[x] = scores.at<float>(l[x], 1) - scores.at<float>(l[x], 0);
      }
    }
    out.regionLabels = r.seg.labels;
    out.regions = r.seg.count;
    pts = r.points;
    out.timings.add("classify", millisecondsSince(t0));
  } else {
    auto t0 = std::chrono::steady_clock::now();
    const PixelPlanes pl = pixelPlanes(view, p.extraction);
    if (p.method == MultiCamMethod::PixelSvm) {
      for (int y = 0; y < size.height; ++y) {
        const float *n = pl.nir.ptr<float>(y), *r = pl.red.ptr<float>(y), *l = pl.lum.ptr<float>(y);
        float* s = out.score.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) s[x] = m.lookup(n[x], r[x], l[x]);
      }
      out.mask.setTo(255, out.score > 0);
    } else {
      out.score = indexImage(pl, p.method);
      out.mask.setTo(255, out.score >= m.threshold);
    }
    out.timings.add("classify", millisecondsSince(t0));
    // Points for the baselines come from the intrinsics (no reference needed).
    const calibration::PmdValidity val =
        calibration::pmdValidity(view.samples.data(), view.amplitude, view.distance, p.extraction.validity, view.pmdSource);
    if (view.mount.heightM > 0)
      pts = calibration::reconstructFromIntrinsics(view.distance, val.valid, view.intrinsics, view.mount, view.pmdSource);
  }
  if (!pts.points.empty()) attachPoints(view, pts, out);
  out.timings.setTotalMs(millisecondsSince(start));
  return out;
}

nlohmann::json MultiCamClassifier::toJson() const {
  const detail::MultiCamModel& m = *model_;
  nlohmann::json j;
  j["format"] = "sylva-multicam-model";
  j["version"] = 1;
  j["method"] = multiCamMethodName(m.params.method);
  j["params"] = MultiCamParams::table().toJson(m.params);
  j["features"] = m.params.method == MultiCamMethod::Regions ? m.params.features.columnNames() : std::vector<std::string>{};
  j["colour_models"] = m.colourModels;
  j["training_samples"] = m.samples;
  j["threshold"] = m.threshold;
  if (m.svm) {
    const ml::Classifier::Files f = m.svm->toFiles("svm.model");
    j["svm"] = {{"model", f.model}, {"sidecar", f.sidecar}};
    j["grid_search"] = m.grid.toJson();
  }
  if (!m.lut.empty()) {
    j["lut"] = {{"lo", {m.lutLo[0], m.lutLo[1], m.lutLo[2]}}, {"hi", {m.lutHi[0], m.lutHi[1], m.lutHi[2]}}};
  }
  return j;
}

MultiCamClassifier MultiCamClassifier::fromJson(const nlohmann::json& j, const std::string& subject) {
  try {
    if (!j.is_object() || j.value("format", "") != "sylva-multicam-model")
      throw Error(subject, "not a MultiCam model (format must be \"sylva-multicam-model\")");
    if (j.value("version", 0) != 1) throw Error(subject, "unsupported MultiCam model version");
    auto m = std::make_unique<detail::MultiCamModel>();
    MultiCamParams::table().readJson(m->params, j.at("params"), "params");
    m->params.validate();
    m->samples = j.value("training_samples", std::size_t{0});
    m->threshold = j.value("threshold", 0.0);
    if (m->params.method == MultiCamMethod::Regions) {
      m->colourModels = j.at("colour_models").get<std::vector<std::vector<float>>>();
      if (m->colourModels.size() != static_cast<std::size_t>(kModels))
        throw Error(subject, "colour_models: expected 3 histograms");
      m->buildQuadratic();
    }
    if (m->params.method == MultiCamMethod::Regions || m->params.method == MultiCamMethod::PixelSvm) {
      const nlohmann::json& s = j.at("svm");
      m->svm = ml::loadClassifierFromBytes(s.at("sidecar").get<std::string>(), s.at("model").get<std::string>(),
                                           subject);
      const std::size_t dims = m->params.method == MultiCamMethod::Regions ? m->params.features.columnNames().size() : 3;
      if (m->svm->dims() != static_cast<int>(dims) || m->svm->classCount() != 2)
        throw Error(subject, "the SVM does not match the model's features");
    }
    if (m->params.method == MultiCamMethod::PixelSvm) {
      const auto lo = j.at("lut").at("lo").get<std::vector<float>>(), hi = j.at("lut").at("hi").get<std::vector<float>>();
      if (lo.size() != 3 || hi.size() != 3) throw Error(subject, "lut: expected 3 bounds");
      m->lutLo = cv::Vec3f(lo[0], lo[1], lo[2]);
      m->lutHi = cv::Vec3f(hi[0], hi[1], hi[2]);
      m->buildLut();
    }
    return MultiCamClassifier(std::move(m));
  } catch (const nlohmann::json::exception& e) {
    throw Error(subject, std::string("malformed MultiCam model: ") + e.what());
  } catch (const Error& e) {
    if (e.subject() == subject) throw;
    throw Error(subject, e.subject() + ": " + e.problem());
  }
}

const MultiCamParams& MultiCamClassifier::params() const noexcept { return model_->params; }
const ml::GridSearchResult& MultiCamClassifier::gridSearch() const noexcept { return model_->grid; }
std::size_t MultiCamClassifier::trainingSamples() const noexcept { return model_->samples; }
double MultiCamClassifier::threshold() const noexcept { return model_->threshold; }
MultiCamClassifier::MultiCamClassifier(std::unique_ptr<detail::MultiCamModel> model) : model_(std::move(model)) {}
MultiCamClassifier::MultiCamClassifier(MultiCamClassifier&&) noexcept = default;
MultiCamClassifier& MultiCamClassifier::operator=(MultiCamClassifier&&) noexcept = default;
MultiCamClassifier::~MultiCamClassifier() = default;

}  // namespace sylva::vegetation
