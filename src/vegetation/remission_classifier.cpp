// Contract: include/sylva/vegetation/remission_classifier.hpp.
#include "sylva/vegetation/remission_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "sylva/calibration/projection.hpp"
#include "sylva/core/error.hpp"
#include "sylva/ml/svm.hpp"
#include "sylva/vegetation/detail/grid_searched_svm.hpp"

namespace sylva::vegetation {

const ParamTable<RemissionParams>& RemissionParams::table() {
  using P = RemissionParams;
  static const ParamTable<P> t = ParamTable<P>()
                                     .integer("maxSamplesPerClass", &P::maxSamplesPerClass, Bounds::atLeast(10),
                                              "training points drawn per class")
                                     .integer("seed", &P::seed, Bounds::any(), "sampling seed");
  return t;
}

void RemissionParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

namespace {

const calibration::Rig& remissionRig(const Frame& f) {
  if (f.camera() == nullptr || f.scan() == nullptr || !f.calibration.rig)
    throw Error(f.id, "the remission baseline needs a camera, a scan and a rig (calibration::attachRig)");
  if (!f.scan()->cloud.hasIntensity()) throw Error(f.id, "the remission baseline needs the scan's intensity");
  return *f.calibration.rig;
}

// Visible points of the frame (index into the cloud) and their (remission, range) rows.
struct VisiblePoints {
  calibration::CloudProjection projection;
  std::vector<std::size_t> index;
  cv::Mat features;  // N x 2 CV_32F
};

VisiblePoints visiblePoints(const Frame& f) {
  const calibration::Rig& rig = remissionRig(f);
  const PointCloud& c = f.scan()->cloud;
  VisiblePoints v;
  v.projection = calibration::projectCloud(c, rig);
  for (std::size_t i = 0; i < c.size(); ++i)
    if (v.projection.visible(i)) v.index.push_back(i);
  v.features = cv::Mat(static_cast<int>(v.index.size()), 2, CV_32F);
  for (std::size_t k = 0; k < v.index.size(); ++k) {
    const std::size_t i = v.index[k];
    v.features.at<float>(static_cast<int>(k), 0) = c.intensity[i];
    v.features.at<float>(static_cast<int>(k), 1) = std::sqrt(c.x[i] * c.x[i] + c.y[i] * c.y[i] + c.z[i] * c.z[i]);
  }
  return v;
}

const cv::Mat& vegetationTruthOf(const Frame& f) {
  const CameraImage* cam = f.camera();
  if (!cam->truth || cam->truth->vegetation.empty()) throw Error(f.id, "frame has no vegetation truth");
  return cam->truth->vegetation;
}

}  // namespace

std::vector<std::uint8_t> visiblePointTruth(const Frame& frame) {
  const VisiblePoints v = visiblePoints(frame);
  const cv::Mat& truth = vegetationTruthOf(frame);
  std::vector<std::uint8_t> out(frame.scan()->cloud.size(), 0);
  const std::uint8_t* t = truth.ptr<std::uint8_t>();
  for (std::size_t i : v.index) out[i] = t[v.projection.pixel[i]] != 0 ? 2 : 1;
  return out;
}

struct RemissionClassifier::Model {
  RemissionParams params;
  std::unique_ptr<ml::SvmClassifier> svm;
  ml::GridSearchResult grid;
  std::size_t points = 0;
};

RemissionClassifier RemissionClassifier::train(const std::vector<Frame>& frames, const RemissionParams& params) {
  params.validate();
  if (frames.empty()) throw Error("remission", "no training frames");
  std::vector<cv::Mat> rows[2];
  for (const Frame& f : frames) {
    const VisiblePoints v = visiblePoints(f);
    const std::uint8_t* t = vegetationTruthOf(f).ptr<std::uint8_t>();
    for (std::size_t k = 0; k < v.index.size(); ++k)
      rows[t[v.projection.pixel[v.index[k]]] != 0 ? 1 : 0].push_back(v.features.row(static_cast<int>(k)));
  }
  if (rows[0].empty() || rows[1].empty()) throw Error("remission", "the training frames need visible points of both classes");
  ml::TrainingSet data;
  data.classNames = {"other", "vegetation"};
  data.featureNames = {"remission", "range"};
  std::mt19937_64 rng(params.seed);
  std::vector<cv::Mat> chosen;
  for (int cls = 0; cls < 2; ++cls) {
    std::vector<cv::Mat>& r = rows[cls];
    std::shuffle(r.begin(), r.end(), rng);
    const std::size_t n = std::min(r.size(), static_cast<std::size_t>(params.maxSamplesPerClass));
    for (std::size_t k = 0; k < n; ++k) {
      chosen.push_back(r[k]);
      data.labels.push_back(cls);
    }
  }
  cv::vconcat(chosen, data.features);
  auto model = std::make_unique<Model>();
  model->params = params;
  model->points = data.size();
  model->svm = detail::trainGridSearchedSvm(data, params.grid, model->grid);
  return RemissionClassifier(std::move(model));
}

std::vector<std::uint8_t> RemissionClassifier::classify(const Frame& frame) const {
  const VisiblePoints v = visiblePoints(frame);
  std::vector<std::uint8_t> out(frame.scan()->cloud.size(), 0);
  if (v.index.empty()) return out;
  const std::vector<int> cls = model_->svm->predict(v.features);
  for (std::size_t k = 0; k < v.index.size(); ++k) out[v.index[k]] = cls[k] == 1 ? 2 : 1;
  return out;
}

const ml::GridSearchResult& RemissionClassifier::gridSearch() const noexcept { return model_->grid; }
std::size_t RemissionClassifier::trainingPoints() const noexcept { return model_->points; }
RemissionClassifier::RemissionClassifier(std::unique_ptr<Model> model) : model_(std::move(model)) {}
RemissionClassifier::RemissionClassifier(RemissionClassifier&&) noexcept = default;
RemissionClassifier& RemissionClassifier::operator=(RemissionClassifier&&) noexcept = default;
RemissionClassifier::~RemissionClassifier() = default;

}  // namespace sylva::vegetation
