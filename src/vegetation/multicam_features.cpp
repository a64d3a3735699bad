// Contract: include/sylva/vegetation/multicam_features.hpp.
#include "sylva/vegetation/multicam_features.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <limits>

#include "sylva/calibration/pmd.hpp"
#include "sylva/core/error.hpp"
#include "sylva/features/texture.hpp"

namespace sylva::vegetation {
namespace {

constexpr float kNoValue = std::numeric_limits<float>::quiet_NaN();

double calibValue(const CalibrationTable& t, const std::string& key, double fallback) {
  const std::vector<double>* v = t.find(key);
  return v != nullptr && !v->empty() ? v->front() : fallback;
}

// Least-squares plane through points (PCA); distances of every point to it.
std::vector<double> planeDistances(const std::vector<cv::Vec3d>& pts) {
  cv::Vec3d mean(0, 0, 0);
  for (const cv::Vec3d& p : pts) mean += p;
  mean *= 1.0 / static_cast<double>(pts.size());
  cv::Matx33d cov = cv::Matx33d::zeros();
  for (const cv::Vec3d& p : pts) {
    const cv::Vec3d q = p - mean;
    cov += q * q.t();
  }
  cv::Mat values, vectors;
  cv::eigen(cv::Mat(cov), values, vectors);  // descending: the last row is the plane normal
  const cv::Vec3d n(vectors.at<double>(2, 0), vectors.at<double>(2, 1), vectors.at<double>(2, 2));
  std::vector<double> d;
  d.reserve(pts.size());
  for (const cv::Vec3d& p : pts) d.push_back(std::abs((p - mean).dot(n)));
  return d;
}

void lap(StageTimings* timings, const char* name, std::chrono::steady_clock::time_point& t0) {
  const auto t1 = std::chrono::steady_clock::now();
  if (timings) timings->add(name, std::chrono::duration<double, std::milli>(t1 - t0).count());
  t0 = t1;
}

}  // namespace

MultiCamView multiCamView(const Frame& frame) {
  const CameraImage* cam = frame.camera("multicam");
  if (cam == nullptr) throw Error(frame.id, "no MultiCam colour image (multicam_NNNN_rgb.png)");
  if (!frame.pmd) throw Error(frame.id, "no PMD samples (multicam_NNNN_pmd_a1..a4.tiff)");
  const CalibrationTable* calib = frame.calibration.find("multicam");
  if (calib == nullptr) throw Error(frame.id, "no MultiCam calibration (multicam_calib.yaml)");
  MultiCamView v;
  v.id = frame.id;
  v.colour = cam->image;
  if (!v.colour.hasRgb()) throw Error(cam->source, "the MultiCam colour image needs red, green and blue");
  const PmdSamples& pmd = *frame.pmd;
  v.samples = pmd.samples;
  v.pmdSource = pmd.source;
  const std::vector<double>* k = calib->find("pmd.camera_matrix");
  if (k == nullptr || k->size() != 9) throw Error(calib->source, "pmd.camera_matrix: expected 9 numbers");
  calibration::MultiCamIntrinsics& in = v.intrinsics;
  in.fx = (*k)[0];
  in.cx = (*k)[2];
  in.fy = (*k)[4];
  in.cy = (*k)[5];
  in.pmdSize = {static_cast<int>(calibValue(*calib, "pmd.width", 0)), static_cast<int>(calibValue(*calib, "pmd.height", 0))};
  in.colourSize = v.colour.size();
  in.block = static_cast<int>(calibValue(*calib, "registration.block", 10));
  in.offsetPx = {static_cast<int>(calibValue(*calib, "registration.offset_x", 0)),
                 static_cast<int>(calibValue(*calib, "registration.offset_y", 0))};
  in.validate(calib->source);
  for (const cv::Mat& s : v.samples)
    if (s.size() != in.pmdSize)
      throw Error(v.pmdSource, "PMD samples are " + std::to_string(s.cols) + "x" + std::to_string(s.rows) +
                                   ", the calibration says " + std::to_string(in.pmdSize.width) + "x" +
                                   std::to_string(in.pmdSize.height));
  if (pmd.modulationHz > 0) {
    const calibration::PmdDecoded d =
        calibration::decodePmd(v.samples[0], v.samples[1], v.samples[2], v.samples[3], pmd.modulationHz);
    v.amplitude = d.amplitude;
    v.distance = d.distance;
  } else if (!pmd.amplitude.empty() && !pmd.distance.empty()) {
    v.amplitude = pmd.amplitude;
    v.distance = pmd.distance;
  } else {
    throw Error(v.pmdSource, "no modulation frequency and no decoded distance to use");
  }
  v.calibrationSource = calib->source;
  v.mount.heightM = calibValue(*calib, "mount.height_m", 0.0);
  v.mount.pitchDeg = calibValue(*calib, "mount.pitch_deg", 0.0);
  if (cam->truth) v.vegetationTruth = vegetationTruthOf(*cam->truth);
  return v;
}

cv::Mat vegetationTruthOf(const PixelTruth& truth) {
  if (!truth.vegetation.empty()) return truth.vegetation;
  if (truth.classes.empty() || !truth.ontology) return {};
  cv::Mat out = cv::Mat::zeros(truth.classes.size(), CV_8UC1);
  cv::Mat classes;
  truth.classes.convertTo(classes, CV_32S);
  for (const char* name : {"grass", "bush", "tree_canopy"})
    if (const auto id = truth.ontology->idOf(name)) out.setTo(255, classes == *id);
  return out;
}

const ParamTable<MultiCamFeatureParams>& MultiCamFeatureParams::table() {
  using P = MultiCamFeatureParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .choice("geometry", &P::geometry,
                  {{"flat-ground", MultiCamGeometry::FlatGround}, {"intrinsics", MultiCamGeometry::Intrinsics}},
                  "3D points: flat-ground reference (eq. 5.2/5.3) or PMD intrinsics")
          .nested("segmentation", &P::segmentation, segmentation::ImageParams::table())
          .nested("validity", &P::validity, calibration::PmdValidityParams::table())
          .real("whiteAmplitudeAt1m", &P::whiteAmplitudeAt1m, Bounds::above(0),
                "PMD amplitude of a white Lambertian target at 1 m (NIR reflectance scale)")
          .real("kappa", &P::kappa, Bounds{0, 1, false, true}, "HSV Value threshold of the histograms")
          .real("textureMinEnergy", &P::textureMinEnergy, Bounds::atLeast(0),
                "uTexf: largest mean AGR below which a region is smooth")
          .integer("textureLevels", &P::textureLevels, Bounds{0, 3}, "pyramid levels of the texture grey image")
          .real("defectMinM", &P::defectMinM, Bounds::atLeast(0), "P_noise: smallest plane distance of a defect (m)");
  return t;
}

void MultiCamFeatureParams::validate(const std::string& prefix) const { table().validate(*this, prefix); }

cv::Mat nirReflectance(const cv::Mat& amplitude, const cv::Mat& distance, double white) {
  cv::Mat out(amplitude.size(), CV_32FC1);
  for (int j = 0; j < amplitude.rows; ++j)
    for (int i = 0; i < amplitude.cols; ++i) {
      const double d = distance.at<float>(j, i);
      out.at<float>(j, i) = std::isfinite(d) ? static_cast<float>(amplitude.at<float>(j, i) * d * d / white) : 0.0f;
    }
  return out;
}

cv::Mat nirOnColourGrid(const cv::Mat& nir, const calibration::MultiCamIntrinsics& in) {
  cv::Mat out = cv::Mat::zeros(in.colourSize, CV_32FC1);
  for (int v = 0; v < out.rows; ++v) {
    float* o = out.ptr<float>(v);
    for (int u = 0; u < out.cols; ++u) {
      const cv::Point p = in.colourToPmd(u, v);
      if (p.x >= 0 && p.y >= 0 && p.x < nir.cols && p.y < nir.rows) o[u] = nir.at<float>(p.y, p.x);
    }
  }
  return out;
}

std::vector<int> majorityLabels(const Segmentation& seg, const cv::Mat& vegetation) {
  std::vector<int> veg(static_cast<std::size_t>(seg.count), 0), all(veg);
  for (int y = 0; y < seg.labels.rows; ++y) {
    const int* l = seg.labels.ptr<int>(y);
    const std::uint8_t* t = vegetation.ptr<std::uint8_t>(y);
    for (int x = 0; x < seg.labels.cols; ++x) {
      if (l[x] < 0) continue;
      ++all[static_cast<std::size_t>(l[x])];
      veg[static_cast<std::size_t>(l[x])] += t[x] != 0 ? 1 : 0;
    }
  }
  std::vector<int> out(veg.size());
  for (std::size_t k = 0; k < veg.size(); ++k) out[k] = 2 * veg[k] > all[k] ? 1 : 0;
  return out;
}

MultiCamRegions multiCamRegions(const MultiCamView& view, const MultiCamFeatureParams& p, bool withTexture,
                                StageTimings* timings) {
  p.validate();
  auto t0 = std::chrono::steady_clock::now();
  MultiCamRegions r;
  const calibration::MultiCamIntrinsics& in = view.intrinsics;
  if (!(view.mount.heightM > 0))
    throw Error(view.calibrationSource.empty() ? view.id : view.calibrationSource,
                "no MultiCam mount (mount.height_m / pitch_deg): the 3D points need the mounting height and pitch");
  r.validity = calibration::pmdValidity(view.samples.data(), view.amplitude, view.distance, p.validity, view.pmdSource);
  if (p.geometry == MultiCamGeometry::FlatGround)
    r.points = calibration::reconstructFlatGround(view.distance, r.validity.valid, view.reference, in, view.mount,
                                                  view.pmdSource);
  else
    r.points = calibration::reconstructFromIntrinsics(view.distance, r.validity.valid, in, view.mount, view.pmdSource);
  r.nirReflectance = nirReflectance(view.amplitude, view.distance, p.whiteAmplitudeAt1m);
  lap(timings, "pmd", t0);

  r.seg = segmentation::segmentImage(view.colour, {Band::Red, Band::Green, Band::Blue}, p.segmentation);
  lap(timings, "segmentation", t0);
  const int n = r.seg.count;
  const auto un = static_cast<std::size_t>(n);

  // Colour statistics per region.
  std::vector<double> redSum(un, 0.0), brightSum(un, 0.0), pixels(un, 0.0);
  const cv::Mat& R = view.colour.band(Band::Red);
  const cv::Mat& G = view.colour.band(Band::Green);
  const cv::Mat& B = view.colour.band(Band::Blue);
  const double scale = 1.0 / view.colour.sourceMax();
  for (int y = 0; y < r.seg.labels.rows; ++y) {
    const int* l = r.seg.labels.ptr<int>(y);
    const float *pr = R.ptr<float>(y), *pg = G.ptr<float>(y), *pb = B.ptr<float>(y);
    for (int x = 0; x < r.seg.labels.cols; ++x) {
      if (l[x] < 0) continue;
      const auto k = static_cast<std::size_t>(l[x]);
      redSum[k] += pr[x] * scale;
      brightSum[k] += (pr[x] + pg[x] + pb[x]) * scale / 3.0;
      pixels[k] += 1;
    }
  }
  features::HsvHistogramParams hp;
  hp.kappa = p.kappa;
  r.hsv = features::regionHsvHistograms(view.colour, r.seg, hp);
  lap(timings, "colour", t0);

  // PMD pixels per region (block centre), NIR, 3D points.
  r.pmdRegion.create(in.pmdSize, CV_32SC1);
  std::vector<double> nirSum(un, 0.0), nirCount(un, 0.0), pmdCount(un, 0.0), invalid(un, 0.0);
  std::vector<std::vector<cv::Vec3d>> pts(un);
  for (int j = 0; j < in.pmdSize.height; ++j)
    for (int i = 0; i < in.pmdSize.width; ++i) {
      const cv::Rect b = in.pmdBlock(i, j);
      const int region = r.seg.labels.at<int>(b.y + b.height / 2, b.x + b.width / 2);
      r.pmdRegion.at<int>(j, i) = region;
      if (region < 0) continue;
      const auto k = static_cast<std::size_t>(region);
      pmdCount[k] += 1;
      if (r.validity.valid.at<std::uint8_t>(j, i) == 0) {
        invalid[k] += 1;
        continue;
      }
      nirSum[k] += r.nirReflectance.at<float>(j, i);
      nirCount[k] += 1;
      const cv::Vec3f q = r.points.points.at<cv::Vec3f>(j, i);
      if (std::isfinite(q[0])) pts[k].emplace_back(q[0], q[1], q[2]);
    }
  r.ndvi.assign(un, kNoValue);
  r.brightness.assign(un, kNoValue);
  r.sSmooth.assign(un, kNoValue);
  r.pNoise.assign(un, kNoValue);
  for (std::size_t k = 0; k < un; ++k) {
    if (pixels[k] > 0) r.brightness[k] = static_cast<float>(brightSum[k] / pixels[k]);
    if (nirCount[k] > 0 && pixels[k] > 0) {
      const double nir = nirSum[k] / nirCount[k], red = redSum[k] / pixels[k];
      if (nir + red > 0) r.ndvi[k] = static_cast<float>(nir / (nir + red));  // IPVI, eq. 5.5
    }
    if (pmdCount[k] == 0) continue;
    double defects = 0;
    if (pts[k].size() >= 4) {
      const std::vector<double> d = planeDistances(pts[k]);
      double sum = 0;
      for (double v : d) sum += v;
      r.sSmooth[k] = static_cast<float>(sum / static_cast<double>(d.size()));
      for (double v : d) {
        const double othersMean = (sum - v) / static_cast<double>(d.size() - 1);
        defects += v > 3.0 * othersMean && v > p.defectMinM ? 1 : 0;
      }
    }
    r.pNoise[k] = static_cast<float>((invalid[k] + defects) / pmdCount[k]);
  }
  lap(timings, "spatial", t0);

  r.uTexf.assign(un, kNoValue);
  if (withTexture) {
    features::UnstructuredPercentageParams tp;
    tp.minMeanEnergy = p.textureMinEnergy;
    const features::UnstructuredPercentageEstimator est(tp);
    cv::Mat gray = features::textureGray(view.colour);
    for (int l = 0; l < p.textureLevels; ++l) cv::pyrDown(gray, gray);
    const Segmentation reduced = features::reduceRegions(r.seg, p.textureLevels);
    const features::UnstructuredPercentage up = est.compute(gray, reduced);
    for (std::size_t k = 0; k < un; ++k)
      if (reduced.size[k] > 0) r.uTexf[k] = up.regionTexture[k];
    lap(timings, "texture", t0);
  }
  return r;
}

}  // namespace sylva::vegetation
