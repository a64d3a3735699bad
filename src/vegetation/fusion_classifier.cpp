// Contract: include/sylva/vegetation/fusion_classifier.hpp.
#include "sylva/vegetation/fusion_classifier.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/color.hpp"
#include "sylva/features/geometry.hpp"
#include "sylva/features/geometry_region.hpp"
#include "sylva/ml/svm.hpp"
#include "sylva/vegetation/camera_lidar_regions.hpp"
#include "sylva/vegetation/detail/grid_searched_svm.hpp"

namespace sylva::vegetation {

const ParamTable<FusionParams>& FusionParams::table() {
  using P = FusionParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice("features", &P::features,
                  {{"all", FusionFeatureSet::All},
                   {"2d", FusionFeatureSet::TwoD},
                   {"3d", FusionFeatureSet::ThreeD}},
                  "Table 4.2 features used: all six, the 2D three or the 3D three")
          .real("segmentationSigma", &P::segmentationSigma, Bounds::atLeast(0),
                "FH pre-smoothing of the depth image (pixels)")
          .real("segmentationK", &P::segmentationK, Bounds::above(0),
                "FH merge constant k (m x pixels)")
          .real("minSizeFraction", &P::minSizeFraction, Bounds{0, 1, false, false},
                "smallest region as a fraction of the IoI pixels")
          .integer("segmentationPyramid", &P::segmentationPyramid, Bounds::between(0, 3),
                   "segment on a Gaussian-pyramid level (0 = full size; 1 = half: about 4x faster)")
          .real("colourWeight", &P::colourWeight, Bounds::atLeast(0),
                "colour in the region graph: m of depth step per unit RGB contrast (0 = depth only)")
          .real("kappa", &P::kappa, Bounds{0, 1, false, false},
                "HSV Value threshold (values / sourceMax)")
          .real("neighbourRadiusM", &P::neighbourRadiusM, Bounds::above(0),
                "support radius of the local point statistics (m)");
  return t;
}

void FusionParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

std::vector<std::string> fusionFeatureNames(FusionFeatureSet set) {
  const std::vector<std::string> twoD = {"intensity_mean", "intensity_std", "d_q"};
  const std::vector<std::string> threeD = {"s_scatter", "s_surface", "d_k"};
  if (set == FusionFeatureSet::TwoD) return twoD;
  if (set == FusionFeatureSet::ThreeD) return threeD;
  std::vector<std::string> all = twoD;
  all.insert(all.end(), threeD.begin(), threeD.end());
  return all;
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Everything of one frame that does not depend on the learned models.
struct FrameRegions {
  CameraLidarRegions base;                         // projection, IoI, regions, visible points
  std::vector<float> intensityMean, intensityStd;  // per region
  features::RegionHistograms hsv;
  std::vector<float> scatter, surface;  // per region (NaN when < 3 points)
  std::vector<features::DistanceHistogram> ranges;
};

CameraLidarRegionParams regionParamsOf(const FusionParams& p) {
  return {p.segmentationSigma, p.segmentationK, p.minSizeFraction, p.segmentationPyramid, p.colourWeight};
}

FrameRegions regionsOf(const Frame& frame, const FusionParams& p, StageTimings& timings) {
  FrameRegions r;
  r.base = cameraLidarRegions(frame, regionParamsOf(p), timings);
  const MultispectralImage& image = frame.camera()->image;
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&](const char* name) {
    const auto t1 = std::chrono::steady_clock::now();
    timings.add(name, std::chrono::duration<double, std::milli>(t1 - t0).count());
    t0 = t1;
  };
  const Segmentation& seg = r.base.seg;
  // 2D: intensity statistics and HSV histograms per region.
  const int n = seg.count;
  std::vector<double> sum(static_cast<std::size_t>(n), 0.0), sum2(sum), count(sum);
  const cv::Mat& R = image.band(Band::Red);
  const cv::Mat& G = image.band(Band::Green);
  const cv::Mat& B = image.band(Band::Blue);
  const double scale = 1.0 / (3.0 * image.sourceMax());
  for (int y = 0; y < seg.labels.rows; ++y) {
    const int* l = seg.labels.ptr<int>(y);
    const float *pr = R.ptr<float>(y), *pg = G.ptr<float>(y), *pb = B.ptr<float>(y);
    for (int x = 0; x < seg.labels.cols; ++x) {
      if (l[x] < 0) continue;
      const double v = (pr[x] + pg[x] + pb[x]) * scale;
      const auto k = static_cast<std::size_t>(l[x]);
      sum[k] += v;
      sum2[k] += v * v;
      count[k] += 1;
    }
  }
  r.intensityMean.assign(static_cast<std::size_t>(n), kNaN);
  r.intensityStd.assign(static_cast<std::size_t>(n), kNaN);
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (count[k] == 0) continue;
    const double m = sum[k] / count[k];
    r.intensityMean[k] = static_cast<float>(m);
    r.intensityStd[k] = static_cast<float>(std::sqrt(std::max(0.0, sum2[k] / count[k] - m * m)));
  }
  features::HsvHistogramParams hp;
  hp.kappa = p.kappa;
  r.hsv = features::regionHsvHistograms(image, seg, hp);
  lap("colour");
  // 3D: local statistics within the region, range histograms.
  const std::vector<std::int32_t>& subRegion = r.base.visibleRegion;
  r.scatter.assign(static_cast<std::size_t>(n), kNaN);
  r.surface.assign(static_cast<std::size_t>(n), kNaN);
  if (r.base.visible.size() >= 3) {
    const features::EigenFeatureSet eig = visibleEigenFeatures(r.base, p.neighbourRadiusM);
    std::vector<double> ss(static_cast<std::size_t>(n), 0.0), su(ss), c(ss);
    for (std::size_t j = 0; j < r.base.visible.size(); ++j) {
      if (!std::isfinite(eig.scattering[j]) || !std::isfinite(eig.planarity[j])) continue;
      const auto k = static_cast<std::size_t>(subRegion[j]);
      ss[k] += eig.scattering[j];
      su[k] += eig.planarity[j];
      c[k] += 1;
    }
    for (std::size_t k = 0; k < ss.size(); ++k)
      if (c[k] >= 3) {
        r.scatter[k] = static_cast<float>(ss[k] / c[k]);
        r.surface[k] = static_cast<float>(su[k] / c[k]);
      }
  }
  r.ranges = features::regionDistanceHistograms(r.base.visible, subRegion, n);
  lap("structure");
  return r;
}

bool emptyHistogram(const features::DistanceHistogram& h) {
  return std::all_of(h.begin(), h.end(), [](double v) { return v == 0; });
}

}  // namespace

namespace detail {
struct FusionModel {
  FusionParams params;
  std::vector<float> hv;
  features::DistanceHistogram hs{};
  std::unique_ptr<features::QuadraticFormDistance> dq;
  std::unique_ptr<features::QuadraticHistogramDistance> dk;
  std::unique_ptr<ml::Classifier> svm;
  ml::GridSearchResult grid;
  std::size_t regions = 0;

  // Feature rows (regions x chosen features) of one frame.
  cv::Mat featureRows(const FrameRegions& r) const {
    const auto names = fusionFeatureNames(params.features);
    cv::Mat f(r.base.seg.count, static_cast<int>(names.size()), CV_32F);
    for (int k = 0; k < r.base.seg.count; ++k) {
      const auto u = static_cast<std::size_t>(k);
      const float dqv = static_cast<float>((*dq)(r.hsv.row(k)));
      const float dkv = emptyHistogram(r.ranges[u]) ? kNaN : static_cast<float>((*dk)(r.ranges[u]));
      const float all[6] = {r.intensityMean[u], r.intensityStd[u], dqv,
                            r.scatter[u],       r.surface[u],      dkv};
      const int first = params.features == FusionFeatureSet::ThreeD ? 3 : 0;
      for (int j = 0; j < f.cols; ++j) f.at<float>(k, j) = all[first + j];
    }
    return f;
  }
};
}  // namespace detail

namespace {

// Region labels from the vegetation truth: 1 when more than half of its pixels are vegetation;
// -1 (not trained on) when at most half of its pixels are in `usable` (empty = all usable).
std::vector<int> regionLabels(const FrameRegions& r, const cv::Mat& truth, const cv::Mat& usable) {
  const auto n = static_cast<std::size_t>(r.base.seg.count);
  std::vector<int> veg(n, 0), used(n, 0), all(n, 0);
  for (int y = 0; y < truth.rows; ++y) {
    const int* l = r.base.seg.labels.ptr<int>(y);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
    const std::uint8_t* u = usable.empty() ? nullptr : usable.ptr<std::uint8_t>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if (l[x] < 0) continue;
      const auto k = static_cast<std::size_t>(l[x]);
      ++all[k];
      if (u != nullptr && u[x] == 0) continue;
      ++used[k];
      veg[k] += t[x] != 0 ? 1 : 0;
    }
  }
  std::vector<int> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = 2 * used[k] <= all[k] ? -1 : (2 * veg[k] > used[k] ? 1 : 0);
  return out;
}

}  // namespace

FusionClassifier FusionClassifier::train(const std::vector<Frame>& frames, const FusionParams& params,
                                         const std::vector<cv::Mat>& truthMasks) {
  params.validate();
  if (frames.empty()) throw Error("fusion", "no training frames");
  if (!truthMasks.empty() && truthMasks.size() != frames.size())
    throw Error("fusion", "truthMasks: " + std::to_string(truthMasks.size()) + " masks for " +
                              std::to_string(frames.size()) + " frames");
  auto model = std::make_unique<detail::FusionModel>();
  model->params = params;
  std::vector<FrameRegions> regions;
  std::vector<std::vector<int>> labels;
  std::vector<std::vector<float>> vegHsv;
  std::vector<features::DistanceHistogram> vegRanges;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const Frame& f = frames[fi];
    StageTimings ignored;
    regions.push_back(regionsOf(f, params, ignored));
    const CameraImage* cam = f.camera();
    if (!cam->truth || cam->truth->vegetation.empty())
      throw Error(f.id, "training frame has no vegetation truth");
    const cv::Mat usable = truthMasks.empty() ? cv::Mat() : truthMasks[fi];
    if (!usable.empty() && (usable.type() != CV_8UC1 || usable.size() != cam->truth->vegetation.size()))
      throw Error(f.id, "truth mask must be CV_8UC1 of the camera's size");
    labels.push_back(regionLabels(regions.back(), cam->truth->vegetation, usable));
    for (int k = 0; k < regions.back().base.seg.count; ++k) {
      if (labels.back()[static_cast<std::size_t>(k)] != 1) continue;
      vegHsv.push_back(regions.back().hsv.histogram(k));
      if (!emptyHistogram(regions.back().ranges[static_cast<std::size_t>(k)]))
        vegRanges.push_back(regions.back().ranges[static_cast<std::size_t>(k)]);
    }
  }
  if (vegHsv.empty() || vegRanges.empty())
    throw Error("fusion", "the training frames hold no vegetation region");
  model->hv = features::histogramModel(vegHsv);
  model->hs = features::scatterModel(vegRanges);
  model->dq = std::make_unique<features::QuadraticFormDistance>(
      features::QuadraticFormDistance::fromModel(model->hv));
  model->dk = std::make_unique<features::QuadraticHistogramDistance>(model->hs);
  ml::TrainingSet data;
  data.classNames = {"other", "vegetation"};
  data.featureNames = fusionFeatureNames(params.features);
  std::vector<cv::Mat> rows;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const cv::Mat f = model->featureRows(regions[i]);
    for (int k = 0; k < f.rows; ++k) {
      if (labels[i][static_cast<std::size_t>(k)] < 0) continue;  // outside the usable truth
      rows.push_back(f.row(k));
      data.labels.push_back(labels[i][static_cast<std::size_t>(k)]);
    }
  }
  cv::vconcat(rows, data.features);
  model->regions = data.size();
  model->svm = detail::trainGridSearchedSvm(data, params.grid, model->grid);
  return FusionClassifier(std::move(model));
}

FusionResult FusionClassifier::classify(const Frame& frame) const {
  const auto start = std::chrono::steady_clock::now();
  FusionResult out;
  const FrameRegions r = regionsOf(frame, model_->params, out.timings);
  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat f = model_->featureRows(r);
  std::vector<int> cls;
  cv::Mat scores;
  if (f.rows > 0) {
    cls = model_->svm->predict(f);
    scores = model_->svm->predictScores(f);
  }
  const cv::Size size = r.base.seg.labels.size();
  out.regions = r.base.seg.count;
  out.regionLabels = r.base.seg.labels;
  out.mask = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  out.known = r.base.ioi.clone();
  out.score = cv::Mat(size, CV_32FC1, cv::Scalar(kNaN));
  for (int y = 0; y < size.height; ++y) {
    const int* l = r.base.seg.labels.ptr<int>(y);
    std::uint8_t* m = out.mask.ptr<std::uint8_t>(y);
    float* s = out.score.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      if (l[x] < 0) continue;
      m[x] = cls[static_cast<std::size_t>(l[x])] == 1 ? 255 : 0;
      s[x] = scores.at<float>(l[x], scores.cols - 1);
    }
  }
  out.known.setTo(0, r.base.seg.labels < 0);
  out.pointLabels.assign(r.base.regionOfPoint.size(), 0);
  for (std::size_t i = 0; i < r.base.regionOfPoint.size(); ++i)
    if (r.base.regionOfPoint[i] >= 0)
      out.pointLabels[i] = cls[static_cast<std::size_t>(r.base.regionOfPoint[i])] == 1 ? 2 : 1;
  const auto t1 = std::chrono::steady_clock::now();
  out.timings.add("classify", std::chrono::duration<double, std::milli>(t1 - t0).count());
  out.timings.setTotalMs(std::chrono::duration<double, std::milli>(t1 - start).count());
  return out;
}

nlohmann::json FusionClassifier::toDocument() const {
  const detail::FusionModel& m = *model_;
  const ml::Classifier::Files files = m.svm->toFiles("fusion.svm");
  return {{"format", kFusionModelFormat},
          {"version", 1},
          {"method", "fusion"},
          {"params", FusionParams::table().toJson(m.params)},
          {"features", fusionFeatureNames(m.params.features)},
          {"h_v", m.hv},
          {"h_s", std::vector<double>(m.hs.begin(), m.hs.end())},
          {"grid_search", {{"C", m.grid.bestC}, {"gamma", m.grid.bestGamma}, {"score", m.grid.bestScore}}},
          {"training_regions", m.regions},
          {"classifier", {{"sidecar", nlohmann::json::parse(files.sidecar)}, {"model", files.model}}}};
}

FusionClassifier FusionClassifier::fromDocument(const nlohmann::json& doc, const std::string& subject) {
  if (!doc.is_object() || !doc.contains("format"))
    throw Error(subject, "not a sylva model document (no \"format\")");
  const std::string format = doc["format"].is_string() ? doc["format"].get<std::string>() : "?";
  if (format != kFusionModelFormat) {
    const std::string method = doc.contains("method") && doc["method"].is_string() ? doc["method"].get<std::string>() : "";
    throw Error(subject, "is a " + format + (method.empty() ? "" : " (method " + method + ")") +
                             " document, not a fusion model (train one with sylva train fusion)");
  }
  try {
    if (doc.at("version").get<int>() != 1)
      throw Error(subject, "fusion model version " + doc.at("version").dump() + " is not supported (1)");
    auto model = std::make_unique<detail::FusionModel>();
    FusionParams::table().readJson(model->params, doc.at("params"), "params");
    model->params.validate("params");
    model->hv = doc.at("h_v").get<std::vector<float>>();
    if (static_cast<int>(model->hv.size()) != features::HsvHistogramParams{}.bins())
      throw Error(subject, "h_v has " + std::to_string(model->hv.size()) + " bins, expected " +
                               std::to_string(features::HsvHistogramParams{}.bins()));
    for (double v : model->hv)
      if (!std::isfinite(v)) throw Error(subject, "h_v holds a non-finite value");
    const auto hs = doc.at("h_s").get<std::vector<double>>();
    if (hs.size() != model->hs.size())
      throw Error(subject, "h_s has " + std::to_string(hs.size()) + " bins, expected " + std::to_string(model->hs.size()));
    std::copy(hs.begin(), hs.end(), model->hs.begin());
    model->dq = std::make_unique<features::QuadraticFormDistance>(features::QuadraticFormDistance::fromModel(model->hv));
    model->dk = std::make_unique<features::QuadraticHistogramDistance>(model->hs);
    const nlohmann::json& gs = doc.at("grid_search");
    model->grid.bestC = gs.at("C").get<double>();
    model->grid.bestGamma = gs.at("gamma").get<double>();
    model->grid.bestScore = gs.at("score").get<double>();
    model->regions = doc.at("training_regions").get<std::size_t>();
    const nlohmann::json& c = doc.at("classifier");
    model->svm = ml::loadClassifierFromBytes(c.at("sidecar").dump(), c.at("model").get<std::string>(), subject);
    if (model->svm->dims() != static_cast<int>(fusionFeatureNames(model->params.features).size()))
      throw Error(subject, "classifier has " + std::to_string(model->svm->dims()) + " features, params.features says " +
                               std::to_string(fusionFeatureNames(model->params.features).size()));
    return FusionClassifier(std::move(model));
  } catch (const nlohmann::json::exception& e) {
    throw Error(subject, std::string("damaged fusion model: ") + e.what());
  } catch (const Error& e) {
    if (e.subject() == subject) throw;
    throw Error(subject, e.what());
  }
}

const FusionParams& FusionClassifier::params() const noexcept { return model_->params; }
const ml::GridSearchResult& FusionClassifier::gridSearch() const noexcept { return model_->grid; }
std::size_t FusionClassifier::trainingRegions() const noexcept { return model_->regions; }
FusionClassifier::FusionClassifier(std::unique_ptr<detail::FusionModel> model)
    : model_(std::move(model)) {}
FusionClassifier::FusionClassifier(FusionClassifier&&) noexcept = default;
FusionClassifier& FusionClassifier::operator=(FusionClassifier&&) noexcept = default;
FusionClassifier::~FusionClassifier() = default;

}  // namespace sylva::vegetation
