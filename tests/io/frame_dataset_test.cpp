// Frame datasets on the shared real data: every kind loads a frame with every sensor it has
// through one API, listing opens no sensor file, loading reads only what is asked, splits follow
// one rule for every kind, and bad items give one error naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include "frame_test_util.hpp"
#include "io_test_util.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/cloud_dataset.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "test_data.hpp"

namespace sylva::io {
namespace {
namespace fs = std::filesystem;
using sylva::test::errorOf;
using sylva::test::dataPath;
using sylva::test::ScratchDir;

std::string spec(const std::string& kind, const std::string& folder) { return kind + ":" + dataPath(folder).string(); }

// Copies a dataset folder (small ones only) so a test can damage files.
void copyTree(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

void truncateFile(const fs::path& path, std::uintmax_t keep) { fs::resize_file(path, keep); }

TEST(FrameDataset, KnowsEveryKind) {
  const auto kinds = frameDatasetKinds();
  for (const char* k : {"sim", "rellis", "kitti", "semantickitti", "camvid", "cwfid", "csv", "synthetic", "oakland"})
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), k), kinds.end()) << k;
  const std::string unknown = errorOf([] { openFrameDataset("nuscenes:/tmp"); });
  EXPECT_NE(unknown.find("nuscenes:/tmp: unknown frame dataset kind 'nuscenes' (known: camvid:, csv:"), std::string::npos)
      << unknown;
  EXPECT_THROW(openFrameDataset("kitti:"), Error);
  EXPECT_THROW(openFrameDataset("kitti:/nonexistent/folder"), Error);
}

TEST(FrameDataset, KittiObjectFrameHasCameraLidarCalibrationAndTheProjectionMatrices) {
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  const FrameDataset ds = openFrameDataset(spec("kitti", "kitti-object-samples"));
  ASSERT_EQ(ds.items.size(), 3u);
  EXPECT_EQ(ds.items[0].id, "000000");
  const SensorSet expected = Sensor::Camera | Sensor::Lidar | Sensor::Calibration;
  EXPECT_EQ(ds.items[0].sensors, expected) << toString(ds.items[0].sensors);
  const Frame f = loadFrame(ds, ds.items[1]);
  EXPECT_EQ(f.sensors(), expected) << toString(f.sensors());
  ASSERT_NE(f.camera("image_2"), nullptr);
  EXPECT_GT(f.camera()->image.cols(), 1000);
  EXPECT_TRUE(f.camera()->image.has(Band::Red));
  EXPECT_FALSE(f.camera()->image.has(Band::Nir));
  ASSERT_NE(f.scan(), nullptr);
  EXPECT_GT(f.scan()->cloud.size(), 100000u);
  EXPECT_EQ(f.scan()->order, ScanOrder::KittiLaserOrder);
  const CalibrationTable* calib = f.calibration.find("camera_lidar");
  ASSERT_NE(calib, nullptr);
  for (const char* key : {"P2", "R0_rect", "Tr_velo_to_cam"}) ASSERT_NE(calib->find(key), nullptr) << key;
  EXPECT_EQ(calib->find("P2")->size(), 12u);
  EXPECT_EQ(calib->find("R0_rect")->size(), 9u);
  EXPECT_GT(calib->find("P2")->front(), 500.0);  // fx in pixels
}

TEST(FrameDataset, SemanticKittiFrameHasBothCamerasLabelledScanStereoAndPose) {
  SYLVA_REQUIRE_DATA("semantickitti-mini");
  const FrameDataset ds = openFrameDataset(spec("semantickitti", "semantickitti-mini"));
  ASSERT_EQ(ds.items.size(), 12u);
  EXPECT_EQ(ds.items[0].id, "00/000000");
  EXPECT_EQ(ds.items[0].group, "00");
  ASSERT_NE(ds.pointOntology, nullptr);
  EXPECT_EQ(ds.pointOntology->find(70)->name, "vegetation");
  const Frame f = loadFrame(ds, ds.items[3]);  // 01/000009
  EXPECT_EQ(f.id, "01/000009");
  EXPECT_EQ(f.sensors(), Sensor::Camera | Sensor::Lidar | Sensor::Stereo | Sensor::Truth | Sensor::Calibration) << toString(f.sensors());
  ASSERT_EQ(f.cameras.size(), 2u);
  EXPECT_EQ(f.cameras[0].name, "image_2");
  EXPECT_EQ(f.cameras[1].name, "image_3");
  const LidarSweep& scan = *f.scan();
  ASSERT_TRUE(scan.cloud.hasLabels());
  EXPECT_EQ(scan.cloud.labels.size(), scan.cloud.size());
  std::set<std::uint32_t> ids(scan.cloud.labels.begin(), scan.cloud.labels.end());
  EXPECT_TRUE(ids.count(40) || ids.count(70)) << "a drive has road or vegetation points";
  for (std::uint32_t id : ids) EXPECT_LT(id, 0x10000u) << "semantic ids are the low 16 bits";
  // KITTI odometry: the stereo baseline is about 0.54 m.
  ASSERT_TRUE(f.stereo);
  EXPECT_NEAR(f.stereo->baselineM, 0.54, 0.02);
  EXPECT_EQ(f.stereo->left.size(), f.cameras[0].image.size());
  ASSERT_NE(f.calibration.find("pose"), nullptr);
  EXPECT_EQ(f.calibration.find("pose")->find("camera_to_world")->size(), 12u);
  EXPECT_GT(f.timeS, 0.0);  // line 9 of times.txt
}

TEST(FrameDataset, RellisFrameHasTheScanTheImageItsLabelsAndTheRigFiles) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const FrameDataset ds = openFrameDataset(spec("rellis", "rellis3d-example"));
  ASSERT_EQ(ds.items.size(), 1u);
  const FrameItem& item = ds.items[0];
  EXPECT_EQ(item.id, "000104");
  EXPECT_EQ(item.sensors, Sensor::Camera | Sensor::Lidar | Sensor::Truth | Sensor::Calibration);
  const Frame f = loadFrame(ds, item);
  ASSERT_NE(f.camera(), nullptr);
  EXPECT_EQ(f.camera()->image.size(), cv::Size(1920, 1200));
  ASSERT_TRUE(f.camera()->truth);
  EXPECT_EQ(f.camera()->truth->classes.size(), cv::Size(1920, 1200));
  ASSERT_NE(f.camera()->truth->ontology, nullptr);
  EXPECT_EQ(f.camera()->truth->ontology->find(3)->name, "grass");
  const LidarSweep& scan = *f.scan();
  EXPECT_EQ(scan.cloud.size(), 131072u);
  EXPECT_EQ(scan.order, ScanOrder::OusterColumnMajor);
  EXPECT_EQ(scan.scanGrid.rows * scan.scanGrid.cols, 131072);
  EXPECT_TRUE(scan.cloud.hasLabels());
  ASSERT_NE(f.calibration.find("lidar_to_camera"), nullptr);
  EXPECT_NE(f.calibration.find("lidar_to_camera")->find("os1_cloud_node-pylon_camera_node.q.w"), nullptr);
  ASSERT_NE(f.calibration.find("camera"), nullptr);
  EXPECT_EQ(f.calibration.find("camera")->find("values")->size(), 4u);  // fx fy cx cy
  // The frame view and the cloud view of rellis: list the same scans.
  const CloudDataset clouds = openCloudDataset(spec("rellis", "rellis3d-example"));
  ASSERT_EQ(clouds.items.size(), ds.items.size());
  EXPECT_EQ(clouds.items[0].id, item.id);
  EXPECT_EQ(loadCloudItem(clouds.items[0]).labels, scan.cloud.labels);
}

TEST(FrameDataset, CamvidFramesCarrySubsetClipGroupAndClassTruth) {
  SYLVA_REQUIRE_DATA("camvid");
  const FrameDataset ds = openFrameDataset(spec("camvid", "camvid"));
  ASSERT_EQ(ds.items.size(), 184u);
  for (const FrameItem& item : ds.items) {
    EXPECT_EQ(item.subset, "train");
    EXPECT_EQ(item.sensors, Sensor::Camera | Sensor::Truth) << item.id;
  }
  ASSERT_NE(ds.pixelOntology, nullptr);
  EXPECT_EQ(ds.pixelOntology->find(5)->name, "tree");
  const Frame f = loadFrame(ds, ds.items[0]);
  ASSERT_TRUE(f.camera()->truth);
  const cv::Mat& classes = f.camera()->truth->classes;
  EXPECT_EQ(classes.size(), cv::Size(480, 360));
  double lo = 0, hi = 0;
  cv::minMaxLoc(classes, &lo, &hi);
  EXPECT_LE(hi, 11.0) << "CamVid ids are 0..11";
  EXPECT_EQ(splitItems(ds, parseSplitSpec("subset=train")).size(), 184u);
  EXPECT_THROW(splitItems(ds, parseSplitSpec("subset=val")), Error);
  // A group split keeps every clip on one side.
  std::set<std::string> trainClips, testClips;
  for (const FrameItem& i : splitItems(ds, parseSplitSpec("train@group"))) trainClips.insert(i.group);
  for (const FrameItem& i : splitItems(ds, parseSplitSpec("test@group"))) testClips.insert(i.group);
  EXPECT_FALSE(trainClips.empty());
  EXPECT_FALSE(testClips.empty());
  for (const std::string& c : trainClips) EXPECT_EQ(testClips.count(c), 0u) << c;
}

TEST(FrameDataset, ImageAndCloudDatasetsAreFrameDatasetsToo) {
  SYLVA_REQUIRE_DATA("cwfid");
  SYLVA_REQUIRE_DATA("oakland");
  const FrameDataset images = openFrameDataset(spec("cwfid", "cwfid"));
  const Dataset old = openDataset(spec("cwfid", "cwfid"));
  ASSERT_EQ(images.items.size(), old.items.size());
  const Frame f = loadFrame(images, images.items[0]);
  EXPECT_EQ(f.id, old.items[0].id);
  ASSERT_NE(f.camera(), nullptr);
  EXPECT_EQ(f.camera()->layout, "cwfid");
  const MultispectralImage direct = loadItemImage(old.items[0]);
  EXPECT_EQ(cv::norm(f.camera()->image.band(Band::Nir), direct.band(Band::Nir), cv::NORM_INF), 0.0);
  ASSERT_TRUE(f.camera()->truth);
  EXPECT_EQ(cv::norm(f.camera()->truth->vegetation, loadItemTruth(old.items[0], direct.size()), cv::NORM_INF), 0.0);

  const FrameDataset clouds = openFrameDataset(spec("oakland", "oakland"));
  const CloudDataset oldClouds = openCloudDataset(spec("oakland", "oakland"));
  ASSERT_EQ(clouds.items.size(), oldClouds.items.size());
  // The rule the cloud commands always used: even positions train, odd positions test.
  const auto trainClouds = splitItems(oldClouds, CloudSplit::Train);
  ASSERT_EQ(trainClouds.size(), (oldClouds.items.size() + 1) / 2);
  for (std::size_t i = 0; i < trainClouds.size(); ++i) EXPECT_EQ(trainClouds[i].id, oldClouds.items[2 * i].id);
  for (CloudSplit s : {CloudSplit::All, CloudSplit::Train, CloudSplit::Test}) {
    const auto a = splitItems(oldClouds, s);
    const auto b = splitItems(clouds, parseSplitSpec(toString(s)));
    ASSERT_EQ(a.size(), b.size()) << toString(s);
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].id, b[i].id);
  }
}

TEST(FrameDataset, LoadingReadsOnlyTheSensorsAsked) {
  SYLVA_REQUIRE_DATA("semantickitti-mini");
  ScratchDir dir;
  fs::create_directories(dir / "sequences");
  copyTree(dataPath("semantickitti-mini") / "sequences" / "04", dir / "sequences/04");
  const FrameDataset ds = openFrameDataset("semantickitti:" + dir.path().string());
  // A broken scan does not matter when only the cameras are asked for ...
  truncateFile(dir / "sequences/04/velodyne/000000.bin", 100);
  const Frame cams = loadFrame(ds, ds.items[0], Sensor::Camera);
  EXPECT_EQ(cams.sensors(), SensorSet(Sensor::Camera));
  EXPECT_EQ(cams.cameras.size(), 2u);
  // ... and is one error naming the file when the lidar is.
  const std::string err = errorOf([&] { loadFrame(ds, ds.items[0], Sensor::Lidar); });
  EXPECT_NE(err.find("04/velodyne/000000.bin"), std::string::npos) << err;
  // A label file that does not match its scan names the label file.
  fs::copy_file(dir / "sequences/04/labels/000009.label", dir / "sequences/04/labels/000000.label",
                fs::copy_options::overwrite_existing);
  fs::copy_file(dataPath("semantickitti-mini") / "sequences/04/velodyne/000000.bin",
                dir / "sequences/04/velodyne/000000.bin", fs::copy_options::overwrite_existing);
  const std::string labelErr = errorOf([&] { loadFrame(ds, ds.items[0], Sensor::Lidar | Sensor::Truth); });
  EXPECT_NE(labelErr.find("labels/000000.label"), std::string::npos) << labelErr;
  // Without truth the same frame loads.
  EXPECT_FALSE(loadFrame(ds, ds.items[0], Sensor::Lidar).has(Sensor::Truth));
  // A missing image (listed, then deleted) names the image.
  fs::remove(dir / "sequences/04/image_3/000009.png");
  const std::string missing = errorOf([&] { loadFrame(ds, ds.items[1], Sensor::Camera); });
  EXPECT_NE(missing.find("image_3/000009.png"), std::string::npos) << missing;
  // A truncated image names the image.
  truncateFile(dir / "sequences/04/image_2/000009.png", 500);
  const std::string truncated = errorOf([&] { loadFrame(ds, ds.items[1], Sensor::Camera); });
  EXPECT_NE(truncated.find("image_2/000009.png"), std::string::npos) << truncated;
}

TEST(FrameDataset, BadCalibrationNamesTheFileAndLine) {
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  ScratchDir dir;
  copyTree(dataPath("kitti-object-samples"), dir / "k");
  {
    std::ofstream out(dir / "k/calib/000001.txt", std::ios::app);
    out << "P4: 1 2 three\n";
  }
  const FrameDataset ds = openFrameDataset("kitti:" + (dir / "k").string());
  const std::string err = errorOf([&] { loadFrame(ds, ds.items[1], Sensor::Calibration); });
  EXPECT_NE(err.find("calib/000001.txt:9"), std::string::npos) << err;
  EXPECT_NE(err.find("'three' is not a number"), std::string::npos) << err;
  // Listing still works and other items load.
  EXPECT_TRUE(loadFrame(ds, ds.items[0]).has(Sensor::Calibration));
}

TEST(FrameDataset, ListingOpensNoSensorFile) {
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  ScratchDir dir;
  copyTree(dataPath("kitti-object-samples"), dir / "k");
  // Unreadable content everywhere: listing only looks at names.
  for (const auto& entry : fs::recursive_directory_iterator(dir / "k"))
    if (entry.is_regular_file() && entry.path().filename() != "README.md") truncateFile(entry.path(), 0);
  const FrameDataset ds = openFrameDataset("kitti:" + (dir / "k").string());
  EXPECT_EQ(ds.items.size(), 3u);
  EXPECT_TRUE(ds.items[2].sensors.has(Sensor::Lidar));
  EXPECT_THROW(loadFrame(ds, ds.items[2]), Error);
}

TEST(FrameSplit, OneRuleForEveryKind) {
  SYLVA_REQUIRE_DATA("semantickitti-mini");
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  for (const std::string& s : {spec("semantickitti", "semantickitti-mini"), spec("kitti", "kitti-object-samples")}) {
    const FrameDataset ds = openFrameDataset(s);
    const auto train = splitItems(ds, parseSplitSpec("train"));
    const auto test = splitItems(ds, parseSplitSpec("test"));
    EXPECT_EQ(train.size() + test.size(), ds.items.size()) << s;
    EXPECT_EQ(train.size(), (ds.items.size() + 1) / 2) << s;
    EXPECT_EQ(train[0].id, ds.items[0].id) << s;
    EXPECT_EQ(test[0].id, ds.items[1].id) << s;
    EXPECT_EQ(splitItems(ds, parseSplitSpec("all@sectors=8")).size(), ds.items.size());
  }
  const FrameDataset sk = openFrameDataset(spec("semantickitti", "semantickitti-mini"));
  // Six sequences: groups 00, 02, 04 train, 01, 03, 05 test.
  std::set<std::string> train;
  for (const FrameItem& i : splitItems(sk, parseSplitSpec("train@seed"))) train.insert(i.group);
  EXPECT_EQ(train, (std::set<std::string>{"00", "02", "04"}));
}

TEST(FrameSplit, SectorMaskAgreesBetweenOrganisedColumnsAndAzimuth) {
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const FrameDataset ds = openFrameDataset(spec("rellis", "rellis3d-example"));
  const Frame f = loadFrame(ds, ds.items[0], Sensor::Lidar);
  const PointCloud& cloud = f.scan()->cloud;
  const SplitSpec train = parseSplitSpec("train@sectors=8"), test = parseSplitSpec("test@sectors=8");
  const auto a = pointSplitMask(cloud, train), b = pointSplitMask(cloud, test);
  std::size_t inTrain = 0, valid = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.x[i] == 0 && cloud.y[i] == 0 && cloud.z[i] == 0) continue;  // no return
    ++valid;
    EXPECT_NE(a[i], b[i]) << "every point is in exactly one part";
    inTrain += a[i];
  }
  // Four of eight equal azimuth sectors: about half the returns, whatever the scene.
  EXPECT_GT(static_cast<double>(inTrain) / valid, 0.25);
  EXPECT_LT(static_cast<double>(inTrain) / valid, 0.75);
}

}  // namespace
}  // namespace sylva::io
