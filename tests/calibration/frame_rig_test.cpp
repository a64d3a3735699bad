// attachRig on frames of every camera + lidar dataset kind: the frame's calibration tables become
// a rig whose projection puts the scan into the first camera. SemanticKITTI's README states that
// about 17k-21k points per scan land in image_2 (its own overlay check); KITTI object and RELLIS
// frames must put thousands of points into the image.
#include <gtest/gtest.h>

#include "sylva/calibration/projection.hpp"
#include "sylva/calibration/rig.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "test_data.hpp"

namespace sylva::calibration {
namespace {

std::size_t landedInFirstCamera(const std::string& spec, const io::FrameItem& item,
                                const io::FrameDataset& ds) {
  Frame f = io::loadFrame(ds, item, Sensor::Camera | Sensor::Lidar | Sensor::Calibration);
  EXPECT_EQ(f.calibration.rig, nullptr) << spec;  // io leaves the typed slot to this module
  attachRig(f);
  EXPECT_NE(f.calibration.rig, nullptr) << spec;
  EXPECT_EQ(f.calibration.rig->camera.size(), f.camera()->image.size()) << spec;
  return projectCloud(f.scan()->cloud, *f.calibration.rig).landed;
}

TEST(FrameRig, SemanticKittiFramesLandAsTheirReadmeSays) {
  SYLVA_REQUIRE_DATA("semantickitti-mini");
  const std::string spec = "semantickitti:" + test::dataPath("semantickitti-mini").string();
  const io::FrameDataset ds = io::openFrameDataset(spec);
  ASSERT_GE(ds.items.size(), 6u);
  for (const io::FrameItem& item : ds.items) {
    const std::size_t n = landedInFirstCamera(spec, item, ds);
    EXPECT_GE(n, 15000u) << item.id;
    EXPECT_LE(n, 23000u) << item.id;
  }
}

TEST(FrameRig, KittiObjectAndRellisFramesGetARig) {
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  SYLVA_REQUIRE_DATA("rellis3d-example");
  for (const std::string& spec : {"kitti:" + test::dataPath("kitti-object-samples").string(),
                                  "rellis:" + test::dataPath("rellis3d-example").string()}) {
    const io::FrameDataset ds = io::openFrameDataset(spec);
    ASSERT_FALSE(ds.items.empty()) << spec;
    EXPECT_GT(landedInFirstCamera(spec, ds.items[0], ds), 5000u) << spec;
  }
}

TEST(FrameRig, AFrameWithoutCalibrationNamesTheFrame) {
  Frame f;
  f.id = "0042";
  try {
    attachRig(f);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "0042: frame has no camera + lidar calibration");
  }
}

}  // namespace
}  // namespace sylva::calibration
