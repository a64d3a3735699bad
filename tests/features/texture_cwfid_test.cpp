// Real data for §6.3.2 on CWFID with Felzenszwalb–Huttenlocher superpixels as R_s (the text's
// choice), in the recommended usage of texture.hpp: superpixels segmented on the full-size false
// colour image (default ImageParams), grey reduced textureLevels() times (CWFID 1296x966 -> 1),
// regions reduced with reduceRegions. The whole 40-image study (all settings, per image) is
// build/bin/sylva_texture_cwfid; docs/methods.md "Results on data" has its table.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "sylva/features/texture.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "test_data.hpp"

namespace {

using namespace sylva::features;

// Images not used when T0, the band and the analysis scale were chosen (those looked at 002 007
// 016 024 034 043 052 058 and then all 40 through the tool).
const char* const kImages[] = {"005", "011", "018", "031", "042", "046", "053", "059"};

struct Frame {
  cv::Mat bgr, mask;  // mask: 0 = vegetation
  sylva::Segmentation superpixels;
  std::vector<int> cls;  // per superpixel: 0 vegetation (>= 90 %), 1 soil (<= 10 %), -1 mixed
};

Frame loadFrame(const char* id) {
  const auto dir = sylva::test::dataPath("cwfid");
  Frame f;
  f.bgr = cv::imread((dir / "images" / (std::string(id) + "_image.png")).string());
  f.mask = cv::imread((dir / "masks" / (std::string(id) + "_mask.png")).string(), cv::IMREAD_GRAYSCALE);
  if (f.bgr.empty() || f.mask.size() != f.bgr.size()) return f;
  f.superpixels = sylva::segmentation::segmentImage(f.bgr, sylva::segmentation::ImageParams{});
  std::vector<int> veg(static_cast<std::size_t>(f.superpixels.count), 0);
  for (int y = 0; y < f.mask.rows; ++y) {
    const int* l = f.superpixels.labels.ptr<int>(y);
    const unsigned char* m = f.mask.ptr<unsigned char>(y);
    for (int x = 0; x < f.mask.cols; ++x)
      if (m[x] == 0) ++veg[static_cast<std::size_t>(l[x])];
  }
  for (int r = 0; r < f.superpixels.count; ++r) {
    const double frac = static_cast<double>(veg[static_cast<std::size_t>(r)]) /
                        f.superpixels.size[static_cast<std::size_t>(r)];
    f.cls.push_back(frac >= 0.9 ? 0 : frac <= 0.1 ? 1 : -1);
  }
  return f;
}

// The eight frames with their superpixels, loaded and segmented once for both tests.
const std::vector<Frame>& frames() {
  static const std::vector<Frame> all = [] {
    std::vector<Frame> v;
    for (const char* id : kImages) v.push_back(loadFrame(id));
    return v;
  }();
  return all;
}

cv::Mat channel(const cv::Mat& bgr, int c) {  // CWFID: 1 = NIR, 2 = red
  cv::Mat g;
  cv::extractChannel(bgr, g, c);
  g.convertTo(g, CV_32F, 1.0 / 255);
  return g;
}

struct ClassMeans {
  double veg = 0, soil = 0;  // per superpixel (unweighted) mean T_R
  double vegArea = 0, soilArea = 0;  // pixel-weighted: turbulent pixels / pixels of the class
  int nVeg = 0, nSoil = 0;
};

// T_R per superpixel of `gray` reduced `levels` times; superpixels that own no reduced pixel are
// skipped.
ClassMeans classMeans(const Frame& f, const cv::Mat& grayFull, int levels) {
  cv::Mat gray = grayFull;
  for (int l = 0; l < levels; ++l) cv::pyrDown(gray, gray);
  const sylva::Segmentation regions = reduceRegions(f.superpixels, levels);
  const auto t = UnstructuredTextureEstimator(UnstructuredTextureParams{}).compute(gray, regions);
  ClassMeans m;
  double vegTurb = 0, soilTurb = 0, vegPix = 0, soilPix = 0;
  for (int r = 0; r < regions.count; ++r) {
    const auto i = static_cast<std::size_t>(r);
    if (regions.size[i] == 0 || f.cls[i] < 0) continue;
    const double tr = t.confidence[i];
    if (f.cls[i] == 0) {
      m.veg += tr;
      ++m.nVeg;
      vegTurb += tr * regions.size[i];
      vegPix += regions.size[i];
    } else {
      m.soil += tr;
      ++m.nSoil;
      soilTurb += tr * regions.size[i];
      soilPix += regions.size[i];
    }
  }
  if (m.nVeg) m.veg /= m.nVeg;
  if (m.nSoil) m.soil /= m.nSoil;
  if (vegPix > 0) m.vegArea = vegTurb / vegPix;
  if (soilPix > 0) m.soilArea = soilTurb / soilPix;
  return m;
}

TEST(TextureRealData, CwfidVegetationSuperpixelsAreMoreUnstructuredInNir) {
  SYLVA_REQUIRE_DATA("cwfid");
  int images = 0;
  double veg = 0, soil = 0, vegFullArea = 0, soilFullArea = 0;
  for (std::size_t i = 0; i < frames().size(); ++i) {
    const Frame& f = frames()[i];
    const char* id = kImages[i];
    ASSERT_FALSE(f.bgr.empty()) << id;
    const cv::Mat nir = channel(f.bgr, 1);
    const int levels = textureLevels(nir.size());
    ASSERT_EQ(levels, 1);
    const ClassMeans m = classMeans(f, nir, levels);
    // Frames with fewer than 3 pure superpixels of a class (CWFID 019, 049, 050) say nothing.
    if (m.nVeg < 3 || m.nSoil < 3) continue;
    ++images;
    veg += m.veg;
    soil += m.soil;
    EXPECT_GT(m.veg, m.soil + 0.01) << "image " << id << " (" << m.nVeg << " veg, " << m.nSoil
                                    << " soil superpixels)";
    // At full size the unweighted superpixel mean does not separate reliably (many small, textured
    // soil superpixels; docs/methods.md), but the pixel-weighted share of turbulent pixels does.
    const ClassMeans full = classMeans(f, nir, 0);
    std::printf("  %s: 1/2 size veg %.3f soil %.3f | full size veg %.3f soil %.3f, pixel-weighted "
                "veg %.3f soil %.3f\n",
                id, m.veg, m.soil, full.veg, full.soil, full.vegArea, full.soilArea);
    EXPECT_GT(full.vegArea, full.soilArea + 0.01) << "image " << id << " (full size, pixel-weighted)";
    vegFullArea += full.vegArea;
    soilFullArea += full.soilArea;
  }
  ASSERT_GE(images, 6);
  veg /= images;
  soil /= images;
  EXPECT_GT(veg, soil + 0.08);
  EXPECT_GT(veg, 1.3 * soil);
  EXPECT_GT(vegFullArea / images, soilFullArea / images + 0.08);
}

// The claim is band-specific: in the visible red band the soil grain (clods, stones, their
// shadows) is more turbulent than the smooth carrot and weed leaves, in every image.
TEST(TextureRealData, CwfidSoilSuperpixelsAreMoreUnstructuredInRed) {
  SYLVA_REQUIRE_DATA("cwfid");
  int images = 0;
  for (std::size_t i = 0; i < frames().size(); ++i) {
    const Frame& f = frames()[i];
    const char* id = kImages[i];
    ASSERT_FALSE(f.bgr.empty()) << id;
    const cv::Mat red = channel(f.bgr, 2);
    const ClassMeans m = classMeans(f, red, textureLevels(red.size()));
    if (m.nVeg < 3 || m.nSoil < 3) continue;
    ++images;
    EXPECT_GT(m.soil, m.veg + 0.03) << "image " << id;
  }
  ASSERT_GE(images, 6);
}

}  // namespace
