// Projection on real and simulated camera + lidar frames.
// - RELLIS-3D: the share of lidar vegetation points (grass, tree, bush) that land on image
//   vegetation pixels, for both directions of transforms.yaml; the default direction must put
//   far more vegetation points on vegetation pixels than the other (as written, the yaml's
//   transform sends almost every point behind the camera) and most of them on vegetation.
// - Simulator (every pixel and point labelled by the renderer): >= 95 % of the visible lidar
//   points land on a pixel of their own class, away from object edges (the 5 x 5 class window of
//   the pixel is uniform, so parallax between the camera and the lidar 0.6 m above it and
//   sub-pixel rounding at silhouettes do not count).
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "calibration_test_util.hpp"
#include "sylva/calibration/projection.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "test_data.hpp"

namespace sylva::calibration {
namespace {

struct Share {
  std::size_t points = 0, hits = 0;
  double value() const {
    return points ? static_cast<double>(hits) / static_cast<double>(points) : 0.0;
  }
};

template <class PixelClass>
Share vegetationShare(const Frame& f, const std::set<std::uint32_t>& veg, PixelClass pixelClass) {
  const CloudProjection proj = projectCloud(f.scan()->cloud, *f.calibration.rig);
  Share s;
  const PointCloud& c = f.scan()->cloud;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!proj.visible(i) || !veg.count(c.labels[i] & 0xFFFFu)) continue;
    ++s.points;
    s.hits += veg.count(pixelClass(proj.pixel[i])) ? 1 : 0;
  }
  return s;
}

TEST(ProjectionData, RellisDirectionIsTheOneThatPutsVegetationOnVegetation) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const io::FrameDataset ds =
      io::openFrameDataset("rellis:" + test::dataPath("rellis3d-example").string());
  ASSERT_FALSE(ds.items.empty());
  const std::set<std::uint32_t> veg = {3, 4, 19};  // grass, tree, bush
  Share share[2];
  for (TransformDirection d : {TransformDirection::AsWritten, TransformDirection::Inverted}) {
    Frame f = io::loadFrame(ds, ds.items[0]);
    RigOptions o;
    o.rellisDirection = d;
    attachRig(f, o);
    const cv::Mat& classes = f.camera()->truth->classes;
    ASSERT_EQ(classes.type(), CV_8UC1);
    share[static_cast<int>(d)] = vegetationShare(
        f, veg, [&](std::int32_t px) -> std::uint32_t { return classes.ptr<std::uint8_t>()[px]; });
    std::printf("[ rellis   ] %-10s %zu vegetation points in view, %.3f on vegetation pixels\n",
                directionName(d), share[static_cast<int>(d)].points,
                share[static_cast<int>(d)].value());
  }
  const Share& chosen = share[static_cast<int>(RigOptions{}.rellisDirection)];
  const Share& other = share[1 - static_cast<int>(RigOptions{}.rellisDirection)];
  EXPECT_GT(chosen.points, 2000u);
  EXPECT_GT(chosen.hits, 10 * other.hits);
  EXPECT_GT(chosen.value(), 0.8);
}

// Fraction of visible lidar points whose pixel has the point's class, over the points whose pixel
// sits inside a uniform (2r+1)^2 class window.
Share ownClassAwayFromEdges(const Frame& f, int r) {
  const cv::Mat& classes = f.camera()->truth->classes;
  const CloudProjection proj = projectCloud(f.scan()->cloud, *f.calibration.rig);
  const PointCloud& c = f.scan()->cloud;
  Share s;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!proj.visible(i)) continue;
    const int row = proj.pixel[i] / classes.cols, col = proj.pixel[i] % classes.cols;
    if (row < r || col < r || row >= classes.rows - r || col >= classes.cols - r) continue;
    const std::uint8_t centre = classes.at<std::uint8_t>(row, col);
    bool uniform = true;
    for (int dy = -r; dy <= r && uniform; ++dy)
      for (int dx = -r; dx <= r && uniform; ++dx)
        uniform = classes.at<std::uint8_t>(row + dy, col + dx) == centre;
    if (!uniform) continue;
    ++s.points;
    s.hits += (c.labels[i] & 0xFFFFu) == centre ? 1 : 0;
  }
  return s;
}

TEST(ProjectionData, SimulatorPointsLandOnTheirOwnClass) {
  test::ScratchDir dir;
  for (const char* preset : {"forest-trail", "corn-field", "campus", "off-road-tall-grass"}) {
    const std::string cmd = test::cliPath().string() +
                            " synth scene --quiet --threads 2 --size 320x240 --seed 11 --preset " +
                            preset + " --out '" + (dir / preset).string() + "' > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const io::FrameDataset ds = io::openFrameDataset("sim:" + (dir / preset).string());
    Frame f = io::loadFrame(ds, ds.items.at(0));
    attachRig(f);
    ASSERT_NE(f.camera(), nullptr);
    ASSERT_TRUE(f.camera()->truth.has_value());
    const Share s = ownClassAwayFromEdges(f, 2);
    std::printf("[ sim      ] %-20s %zu points away from edges, %.4f on their own class\n", preset,
                s.points, s.value());
    EXPECT_GT(s.points, 2000u) << preset;
    EXPECT_GE(s.value(), 0.95) << preset;
  }
}

}  // namespace
}  // namespace sylva::calibration
