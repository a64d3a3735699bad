// sylva_vegetation_overlays — the documentation images docs/images/veg_cwfid.png and
// docs/images/veg_synth_<group>.png: for 5 CWFID images and for 5 synthetic scenes of each lighting
// group of Table 6.1, one row per image with one tile per method (default index:ndvi | spreading),
// each tile the image with the method's mask coloured against the truth:
//   green = vegetation found (TP), red = false vegetation (FP), blue = vegetation missed (FN),
//   uncoloured = correct background (TN).
//
//   build/bin/sylva_vegetation_overlays CWFID_DIR OUT_DIR [--methods LIST] [--width PX]
//                                       [--cwfid-params FILE] [--synth-params FILE]
//                                       [--cwfid-set KEY=VALUE ...] [--synth-set KEY=VALUE ...]
//   e.g. build/bin/sylva_vegetation_overlays ../shared/data/cwfid docs/images
//            --cwfid-params data/params/spreading_cwfid.json   (one line)
//
// --cwfid-params / --synth-params load a spreading parameter file (sylva train spreading's output)
// and --cwfid-set / --synth-set override single parameters, for that half only (CWFID's passive
// camera needs the CWFID parameter file: the dissertation's MNDVI seed thresholds never fire there).
// CWFID: the images at positions 0, n/5, 2n/5, 3n/5, 4n/5 of the sorted dataset (layout cwfid,
// shown as colour infrared: NIR -> red, red -> green and blue). Synthetic: seeds 1..5 at 320x240
// with the active NIR source (the "led" half of the robustness study), gamma-encoded for display.
// Otherwise default parameters for every method (the shipped ones), nothing tuned per image.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/synth/scene.hpp"
#include "sylva/vegetation/detector.hpp"

namespace {

using sylva::Band;
using sylva::MultispectralImage;

// 8-bit display of one plane: value / sourceMax, optionally gamma-encoded (linear synthetic data).
cv::Mat plane8(const MultispectralImage& img, Band b, bool gamma) {
  cv::Mat v = img.band(b) / img.sourceMax(), out;
  if (gamma) cv::pow(v, 1.0 / 2.2, v);
  v.convertTo(out, CV_8U, 255.0);
  return out;
}

cv::Mat background(const MultispectralImage& img, bool gamma) {
  cv::Mat bgr;
  if (img.has(Band::Green) && img.has(Band::Blue)) {
    cv::merge(std::vector<cv::Mat>{plane8(img, Band::Blue, gamma), plane8(img, Band::Green, gamma),
                                   plane8(img, Band::Red, gamma)},
              bgr);
  } else {  // red + NIR: colour infrared
    const cv::Mat r = plane8(img, Band::Red, gamma);
    cv::merge(std::vector<cv::Mat>{r, r, plane8(img, Band::Nir, gamma)}, bgr);
  }
  return bgr;
}

// The image with the mask's TP / FP / FN coloured (50 % tint) and the method's name on top.
cv::Mat errorTile(const cv::Mat& bgr, const cv::Mat& mask, const cv::Mat& truth, const std::string& label,
                  int width) {
  cv::Mat out = bgr.clone();
  for (int y = 0; y < out.rows; ++y) {
    cv::Vec3b* px = out.ptr<cv::Vec3b>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      const bool p = m[x] != 0, v = t[x] != 0;
      if (!p && !v) continue;
      const cv::Vec3b tint = p && v ? cv::Vec3b(0, 220, 0) : p ? cv::Vec3b(0, 0, 255) : cv::Vec3b(255, 64, 0);
      for (int c = 0; c < 3; ++c) px[x][c] = static_cast<std::uint8_t>((px[x][c] + tint[c]) / 2);
    }
  }
  const int height = static_cast<int>(std::lround(static_cast<double>(out.rows) * width / out.cols));
  cv::resize(out, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::rectangle(out, cv::Rect(0, 0, width, 14), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(out, label, cv::Point(3, 11), cv::FONT_HERSHEY_SIMPLEX, 0.33, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return out;
}

cv::Mat row(const MultispectralImage& img, const cv::Mat& truth, bool gamma,
            const std::vector<std::unique_ptr<sylva::vegetation::Detector>>& methods, const std::string& id,
            int width) {
  const cv::Mat bgr = background(img, gamma);
  std::vector<cv::Mat> tiles;
  for (const auto& m : methods) {
    const sylva::vegetation::VegetationDetection d = m->detect(img);
    const std::uint64_t tp = static_cast<std::uint64_t>(cv::countNonZero(d.mask & truth));
    const std::uint64_t union_ = static_cast<std::uint64_t>(cv::countNonZero(d.mask | truth));
    char label[160];
    std::snprintf(label, sizeof label, "%s%s IoU %.2f", id.empty() ? "" : (id + " ").c_str(), m->name().c_str(),
                  union_ ? static_cast<double>(tp) / static_cast<double>(union_) : 1.0);
    tiles.push_back(errorTile(bgr, d.mask, truth, label, width));
  }
  cv::Mat out;
  cv::hconcat(tiles, out);
  return out;
}

void writePanel(const std::filesystem::path& path, const std::vector<cv::Mat>& rows) {
  cv::Mat panel;
  cv::vconcat(rows, panel);
  sylva::io::writeImageAtomic(path, panel);
  std::printf("wrote %s (%dx%d)\n", path.c_str(), panel.cols, panel.rows);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: sylva_vegetation_overlays CWFID_DIR OUT_DIR [--methods LIST] [--width PX]\n"
                         "       [--cwfid-params FILE] [--synth-params FILE]\n"
                         "       [--cwfid-set KEY=VALUE ...] [--synth-set KEY=VALUE ...]\n"
                         "example: build/bin/sylva_vegetation_overlays ../shared/data/cwfid docs/images\n");
    return 2;
  }
  try {
    const std::filesystem::path out = argv[2];
    std::string methodList = "index:ndvi,spreading";
    int width = 160;
    sylva::vegetation::DetectorConfig cwfidConfig, synthConfig;
    for (int a = 3; a < argc; ++a) {
      const std::string arg = argv[a];
      if (a + 1 >= argc) throw sylva::Error(arg, "needs a value");
      const std::string value = argv[++a];
      const auto eq = value.find('=');
      if (arg == "--methods") {
        methodList = value;
      } else if (arg == "--width") {
        width = std::stoi(value);
      } else if (arg == "--cwfid-params" || arg == "--synth-params") {
        auto& config = arg == "--cwfid-params" ? cwfidConfig : synthConfig;
        config.spreading = sylva::vegetation::loadSpreadingParams(value, config.spreading);
      } else if ((arg == "--cwfid-set" || arg == "--synth-set") && eq != std::string::npos) {
        (arg == "--cwfid-set" ? cwfidConfig : synthConfig)
            .spreading.applyOverride(value.substr(0, eq), value.substr(eq + 1));
      } else {
        throw sylva::Error(arg, "unknown option or bad value '" + value + "'");
      }
    }
    cwfidConfig.spreading.validate();
    synthConfig.spreading.validate();
    const auto methods = sylva::vegetation::makeDetectors(methodList, cwfidConfig);
    const auto synthMethods = sylva::vegetation::makeDetectors(methodList, synthConfig);

    const sylva::io::Dataset cwfid = sylva::io::openDataset(std::string("cwfid:") + argv[1]);
    std::vector<cv::Mat> rows;
    const std::size_t n = cwfid.items.size();
    for (std::size_t k = 0; k < 5 && k < n; ++k) {
      const sylva::io::DatasetItem& item = cwfid.items[k * n / 5];
      const MultispectralImage img = sylva::io::loadItemImage(item);
      rows.push_back(row(img, sylva::io::loadItemTruth(item, img.size()), false, methods, item.id, width));
    }
    writePanel(out / "veg_cwfid.png", rows);

    for (sylva::synth::Lighting l : sylva::synth::allLightings()) {
      rows.clear();
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        sylva::synth::SceneParams p;
        p.width = 320;
        p.height = 240;
        p.seed = seed;
        p.lighting = l;
        p.activeNir = true;
        const sylva::synth::Scene s = sylva::synth::generateScene(p);
        rows.push_back(row(s.image, s.vegetationMask, true, synthMethods, "", width));
      }
      writePanel(out / ("veg_synth_" + std::string(sylva::synth::lightingName(l)) + ".png"), rows);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva_vegetation_overlays: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
