// Disparity readers: PFM (bottom-up rows, endianness), KITTI 16-bit / 256, Middlebury 8-bit / s,
// float TIFF, masks; and the real ground truths of ../shared/data.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <fstream>

#include "io_test_util.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/disparity_io.hpp"
#include "test_data.hpp"

namespace sylva::io {
namespace {

void writePfm(const std::filesystem::path& path, const cv::Mat& topFirst, bool littleEndian, const std::string& extraHeader = "") {
  std::ofstream out(path, std::ios::binary);
  out << "Pf\n" << topFirst.cols << " " << topFirst.rows << "\n" << (littleEndian ? "-1.0" : "1.0") << "\n" << extraHeader;
  for (int y = topFirst.rows - 1; y >= 0; --y)
    for (int x = 0; x < topFirst.cols; ++x) {
      float v = topFirst.at<float>(y, x);
      unsigned char b[4];
      std::memcpy(b, &v, 4);
      if (!littleEndian) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
      out.write(reinterpret_cast<const char*>(b), 4);
    }
}

TEST(DisparityIo, PfmRowsComeBackTopFirstInEitherByteOrder) {
  test::ScratchDir dir;
  cv::Mat m(3, 4, CV_32FC1);
  for (int i = 0; i < 12; ++i) m.at<float>(i / 4, i % 4) = 1.5f + float(i);
  m.at<float>(2, 3) = std::numeric_limits<float>::infinity();
  for (bool little : {true, false}) {
    writePfm(dir / "d.pfm", m, little);
    const cv::Mat d = readDisparity(dir / "d.pfm");
    ASSERT_EQ(d.size(), m.size());
    EXPECT_FLOAT_EQ(d.at<float>(0, 0), 1.5f);
    EXPECT_FLOAT_EQ(d.at<float>(2, 2), 11.5f);
    EXPECT_TRUE(std::isnan(d.at<float>(2, 3)));  // inf = unknown
  }
}

TEST(DisparityIo, TruncatedOrMalformedPfmThrowsNamingTheFile) {
  test::ScratchDir dir;
  {
    std::ofstream out(dir / "t.pfm", std::ios::binary);
    out << "Pf\n100 100\n-1.0\n" << std::string(40, '\0');
  }
  try {
    readDisparity(dir / "t.pfm");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), (dir / "t.pfm").string());
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
  {
    std::ofstream out(dir / "b.pfm", std::ios::binary);
    out << "P6\n1 1\n255\n";
  }
  EXPECT_THROW(readDisparity(dir / "b.pfm"), Error);
}

TEST(DisparityIo, SixteenBitPngIsKittiOver256AndZeroIsUnknown) {
  test::ScratchDir dir;
  cv::Mat m(2, 3, CV_16UC1, cv::Scalar(0));
  m.at<std::uint16_t>(0, 1) = 256 * 10 + 128;
  cv::imwrite((dir / "k.png").string(), m);
  const cv::Mat d = readDisparity(dir / "k.png");
  EXPECT_FLOAT_EQ(d.at<float>(0, 1), 10.5f);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(readDisparity(dir / "k.png", 128).at<float>(0, 1), 21.0f);
}

TEST(DisparityIo, EightBitNeedsItsScale) {
  test::ScratchDir dir;
  cv::Mat m(2, 2, CV_8UC1, cv::Scalar(40));
  m.at<std::uint8_t>(1, 1) = 0;
  cv::imwrite((dir / "m.png").string(), m);
  EXPECT_THROW(readDisparity(dir / "m.png"), Error);
  const cv::Mat d = readDisparity(dir / "m.png", 4);
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 10.0f);
  EXPECT_TRUE(std::isnan(d.at<float>(1, 1)));
  // An explicit invalid value, compared before scaling.
  EXPECT_TRUE(std::isnan(readDisparity(dir / "m.png", 4, 40.0).at<float>(0, 0)));
  EXPECT_THROW(readDisparity(dir / "m.png", -1), Error);
}

TEST(DisparityIo, FloatTiffKeepsValuesAndMasksReadAsZeroOr255) {
  test::ScratchDir dir;
  cv::Mat m(2, 2, CV_32FC1, cv::Scalar(7.25f));
  m.at<float>(0, 1) = 0.0f;
  m.at<float>(1, 0) = -1.0f;
  cv::imwrite((dir / "f.tiff").string(), m);
  const cv::Mat d = readDisparity(dir / "f.tiff");
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 7.25f);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 1)));
  EXPECT_TRUE(std::isnan(d.at<float>(1, 0)));
  cv::Mat mask(2, 2, CV_8UC1, cv::Scalar(0));
  mask.at<std::uint8_t>(0, 0) = 1;
  cv::imwrite((dir / "mask.png").string(), mask);
  const cv::Mat r = readMask(dir / "mask.png");
  EXPECT_EQ(r.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(cv::countNonZero(r), 1);
  EXPECT_THROW(readDisparity(dir / "missing.png", 4), Error);
}

TEST(DisparityIoData, RealGroundTruthsReadInTheirLayouts) {
  SYLVA_REQUIRE_DATA("middlebury-cones");
  SYLVA_REQUIRE_DATA("middlebury-stereo");
  SYLVA_REQUIRE_DATA("kitti-stereo");
  const auto range = [](const cv::Mat& d) {
    double lo = 1e9, hi = 0;
    int n = 0;
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x)
        if (const float v = d.at<float>(y, x); std::isfinite(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v)), ++n;
    return std::tuple(lo, hi, double(n) / d.total());
  };
  const cv::Mat cones = readDisparity(test::dataPath("middlebury-cones/disp_left.tif"));
  EXPECT_EQ(cones.size(), cv::Size(450, 375));
  auto [lo, hi, share] = range(cones);
  EXPECT_GT(lo, 1.0);  // Cones' disparities span about 5..60 px
  EXPECT_LT(hi, 70.0);
  EXPECT_GT(share, 0.8);
  const cv::Mat tsukuba = readDisparity(test::dataPath("middlebury-stereo/tsukuba/groundtruth.bmp"), 16);
  std::tie(lo, hi, share) = range(tsukuba);
  EXPECT_EQ(tsukuba.size(), cv::Size(384, 288));
  EXPECT_GE(lo, 4.0);  // tsukuba: 5..14 px
  EXPECT_LE(hi, 16.0);
  const cv::Mat kitti = readDisparity(test::dataPath("kitti-stereo/disp_occ_0/000000_10.png"));
  std::tie(lo, hi, share) = range(kitti);
  EXPECT_GT(share, 0.1);
  EXPECT_LT(share, 0.5);
  EXPECT_LT(hi, 256.0);
  const cv::Mat occ = readMask(test::dataPath("middlebury-cones/occlusion.png"));
  EXPECT_EQ(occ.size(), cv::Size(450, 375));
  const double visible = cv::countNonZero(occ) / double(occ.total());
  EXPECT_GT(visible, 0.7);  // 255 = non-occluded, the Middlebury convention
  EXPECT_LT(visible, 1.0);
  const cv::Mat nonocc = readMask(test::dataPath("middlebury-stereo/teddy/teddy_mask_nonocc.bmp"));
  EXPECT_GT(cv::countNonZero(nonocc), 0.7 * nonocc.total());
}

}  // namespace
}  // namespace sylva::io
