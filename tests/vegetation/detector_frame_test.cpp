// Detectors on multi-sensor frames (vegetation/detector.hpp, core/frame.hpp): image-only detectors
// take the frame's camera unchanged; a detector that declares more sensors is refused a frame
// without them.
#include <gtest/gtest.h>

#include "sylva/core/error.hpp"
#include "sylva/vegetation/detector.hpp"

namespace sylva::vegetation {
namespace {

MultispectralImage plantAndSoil() {
  cv::Mat r(4, 8, CV_8U, cv::Scalar(100)), n(4, 8, CV_8U, cv::Scalar(110));
  r(cv::Rect(0, 0, 4, 4)).setTo(20);  // left half: NDVI 0.8
  n(cv::Rect(0, 0, 4, 4)).setTo(180);
  MultispectralImage img({8, 4}, 255);
  img.setBand(Band::Red, r);
  img.setBand(Band::Nir, n);
  return img;
}

Frame cameraFrame() {
  Frame f;
  f.id = "item7";
  CameraImage cam;
  cam.name = "camera";
  cam.layout = "rgb+nir";
  cam.image = plantAndSoil();
  f.cameras.push_back(cam);
  return f;
}

TEST(DetectorFrame, ImageOnlyDetectorsTakeTheFramesCamera) {
  const auto d = makeDetector("index:ndvi");
  EXPECT_EQ(d->sensors(), SensorSet(Sensor::Camera));
  const VegetationDetection fromFrame = d->detectFrame(cameraFrame());
  const VegetationDetection fromImage = d->detect(plantAndSoil());
  EXPECT_EQ(cv::countNonZero(fromFrame.mask != fromImage.mask), 0);
  EXPECT_EQ(cv::countNonZero(fromFrame.mask), 16);  // the plant half
}

// A detector that needs camera and lidar (as camera + lidar fusion will).
class NeedsLidar final : public Detector {
 public:
  const std::string& name() const noexcept override { return name_; }
  nlohmann::json parameters() const override { return {{"method", "test"}}; }
  VegetationDetection detect(const MultispectralImage& image) const override {
    return {cv::Mat(image.size(), CV_8U, cv::Scalar(0)), {}, {}, nlohmann::json::object(), 0.0};
  }
  SensorSet sensors() const override { return Sensor::Camera | Sensor::Lidar; }

 private:
  std::string name_ = "needs-lidar";
};

TEST(DetectorFrame, MissingDeclaredSensorsAreAnErrorNamingTheItem) {
  const NeedsLidar d;
  try {
    d.detectFrame(cameraFrame());
    FAIL() << "a frame without lidar was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "item7");
    EXPECT_NE(e.problem().find("lidar"), std::string::npos) << e.problem();
  }
  Frame withScan = cameraFrame();
  LidarSweep sweep;
  sweep.cloud.push(1.0f, 2.0f, 3.0f);
  withScan.scans.push_back(sweep);
  EXPECT_NO_THROW(d.detectFrame(withScan));
  EXPECT_THROW(makeDetector("index:ndvi")->detectFrame(Frame{}), Error);
}

}  // namespace
}  // namespace sylva::vegetation
