// sim:DIR on a real simulator run: two `sylva synth scene` runs (two seeds) in one folder form one
// dataset; a frame of the all-sensor run carries every sensor the simulator wrote, with truth,
// motion truth and calibration; the seed split keeps each run on one side; damaged files give
// one error naming the file. One test (one process) so the runs are rendered once (~3 s CPU).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "frame_test_util.hpp"
#include "io_test_util.hpp"
#include "sylva/calibration/pmd.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "test_data.hpp"

namespace sylva::io {
namespace {
namespace fs = std::filesystem;
using sylva::test::errorOf;

void synth(const fs::path& out, const std::string& args) {
  const std::string cmd = sylva::test::cliPath().string() + " synth scene --quiet --threads 2 --lidar lms221 --out '" +
                          out.string() + "' " + args + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(SimFrames, EverySensorOfEveryRunThroughOneApi) {
  sylva::test::ScratchDir dir;
  synth(dir / "runs/seed4", "--seed 4 --sensors camera,lidar --frames 2 --size 64x48");
  synth(dir / "runs/seed5", "--seed 5 --sensors camera,lidar,multicam,stereo --frames 1 --size 64x48 --wind 0");

  // One run alone: ids are the frame numbers.
  const FrameDataset one = openFrameDataset("sim:" + (dir / "runs/seed4").string());
  ASSERT_EQ(one.items.size(), 2u);
  EXPECT_EQ(one.items[0].id, "0000");
  EXPECT_EQ(one.items[1].sensors, Sensor::Camera | Sensor::Lidar | Sensor::Truth | Sensor::Calibration)
      << toString(one.items[1].sensors);

  // The folder of runs: ids RUN/NNNN, group = run.
  const FrameDataset ds = openFrameDataset("sim:" + (dir / "runs").string());
  ASSERT_EQ(ds.items.size(), 3u);
  EXPECT_EQ(ds.items[2].id, "seed5/0000");
  EXPECT_EQ(ds.items[2].group, "seed5");
  ASSERT_NE(ds.pixelOntology, nullptr);
  EXPECT_TRUE(ds.pixelOntology->idOf("grass").has_value());
  EXPECT_EQ(ds.items[2].sensors, SensorSet::all()) << toString(ds.items[2].sensors);

  const Frame f = loadFrame(ds, ds.items[2]);
  EXPECT_EQ(f.sensors(), SensorSet::all()) << toString(f.sensors());
  // Rig camera: R, G, B, NIR with class, vegetation and depth truth and motion truth.
  const CameraImage* cam = f.camera("camera");
  ASSERT_NE(cam, nullptr);
  EXPECT_EQ(cam->image.size(), cv::Size(64, 48));
  EXPECT_EQ(cam->image.bands().size(), 4u);
  ASSERT_TRUE(cam->truth);
  EXPECT_EQ(cam->truth->classes.size(), cam->image.size());
  EXPECT_FALSE(cam->truth->vegetation.empty());
  EXPECT_FALSE(cam->truth->depth.empty());
  ASSERT_TRUE(cam->motion);
  EXPECT_EQ(cam->motion->flow.type(), CV_32FC2);
  EXPECT_EQ(cam->motion->flow.size(), cam->image.size());
  // The MultiCam's colour camera and its PMD: the samples decode to the stored distance.
  ASSERT_NE(f.camera("multicam"), nullptr);
  ASSERT_TRUE(f.pmd);
  EXPECT_EQ(f.pmd->size(), cv::Size(64, 48));
  EXPECT_EQ(f.pmd->block, 10);
  EXPECT_DOUBLE_EQ(f.pmd->modulationHz, 20e6);
  const calibration::PmdDecoded dec =
      calibration::decodePmd(f.pmd->samples[0], f.pmd->samples[1], f.pmd->samples[2], f.pmd->samples[3], f.pmd->modulationHz);
  ASSERT_EQ(f.pmd->distance.size(), dec.distance.size());
  EXPECT_LT(cv::norm(dec.distance, f.pmd->distance, cv::NORM_INF), 1e-3);
  ASSERT_TRUE(f.pmd->truth);
  EXPECT_FALSE(f.pmd->truth->rangeTruth.empty());
  // Stereo: disparity truth obeys d = fx B / Z on the calibration that came with it.
  ASSERT_TRUE(f.stereo);
  EXPECT_DOUBLE_EQ(f.stereo->baselineM, 0.14);
  ASSERT_TRUE(f.stereo->truth);
  const cv::Mat& disp = f.stereo->truth->disparity;
  const cv::Mat& depth = f.stereo->truth->depth;
  int checked = 0;
  for (int y = 0; y < disp.rows; y += 37)
    for (int x = 0; x < disp.cols; x += 41)
      if (std::isfinite(depth.at<float>(y, x)) && depth.at<float>(y, x) > 0) {
        EXPECT_NEAR(disp.at<float>(y, x), f.stereo->focalPx * f.stereo->baselineM / depth.at<float>(y, x), 1e-2);
        ++checked;
      }
  EXPECT_GT(checked, 20);
  // Lidar with point classes and instances; calibration tables and the frame's pose.
  const LidarSweep* scan = f.scan();
  ASSERT_NE(scan, nullptr);
  EXPECT_GT(scan->cloud.size(), 100u);
  EXPECT_TRUE(scan->cloud.hasLabels());
  for (const char* role : {"camera_lidar", "lidar_to_camera", "camera", "multicam", "stereo", "motion", "pose"})
    EXPECT_NE(f.calibration.find(role), nullptr) << role;
  EXPECT_EQ(f.calibration.find("camera_lidar")->find("Tr_velo_to_cam")->size(), 12u);
  EXPECT_DOUBLE_EQ(f.timeS, 0.0);

  // Only what is asked: a camera-only load has no lidar, truth or motion.
  const Frame camOnly = loadFrame(ds, ds.items[2], Sensor::Camera);
  EXPECT_EQ(camOnly.sensors(), SensorSet(Sensor::Camera));
  EXPECT_EQ(camOnly.cameras.size(), 2u);

  // The seed split: the runs, never their frames, go to train or test.
  const auto train = splitItems(ds, parseSplitSpec("train@seed"));
  const auto test = splitItems(ds, parseSplitSpec("test@seed"));
  ASSERT_EQ(train.size(), 2u);
  EXPECT_EQ(train[0].group, "seed4");
  EXPECT_EQ(train[1].group, "seed4");
  ASSERT_EQ(test.size(), 1u);
  EXPECT_EQ(test[0].group, "seed5");

  // The camera frames are also today's synthetic: dataset (manifest.csv), with the same pixels.
  const Dataset old = openDataset("synthetic:" + (dir / "runs/seed4").string());
  ASSERT_EQ(old.items.size(), 2u);
  const MultispectralImage direct = loadItemImage(old.items[1]);
  const Frame f1 = loadFrame(one, one.items[1], Sensor::Camera);
  EXPECT_EQ(cv::norm(direct.band(Band::Nir), f1.camera()->image.band(Band::Nir), cv::NORM_INF), 0.0);

  // Damaged files: one error naming the file.
  fs::resize_file(dir / "runs/seed5/multicam_0000_pmd_a3.tiff", 64);
  std::string err = errorOf([&] { loadFrame(ds, ds.items[2], Sensor::Pmd); });
  EXPECT_NE(err.find("multicam_0000_pmd_a3.tiff"), std::string::npos) << err;
  fs::resize_file(dir / "runs/seed5/camera_0000_flow.flo", 100);
  err = errorOf([&] { loadFrame(ds, ds.items[2], Sensor::Camera | Sensor::Motion); });
  EXPECT_NE(err.find("camera_0000_flow.flo: truncated"), std::string::npos) << err;
  fs::remove(dir / "runs/seed4/lidar_0001.label");
  fs::resize_file(dir / "runs/seed4/lidar_0000.label", 8);
  err = errorOf([&] { loadFrame(ds, ds.items[0], Sensor::Lidar | Sensor::Truth); });
  EXPECT_NE(err.find("lidar_0000.label"), std::string::npos) << err;
  // A folder with no run in it.
  fs::create_directories(dir / "empty/sub");
  EXPECT_THROW(openFrameDataset("sim:" + (dir / "empty").string()), Error);
}

}  // namespace
}  // namespace sylva::io
