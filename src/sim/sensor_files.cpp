#include "sensor_files.hpp"

#include <opencv2/core.hpp>

#include <vector>

#include "sylva/io/atomic_write.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim::detail {

std::string yamlCameraMatrix(const CameraModel& c) {
  return "[" + yamlNumber(c.fx) + ", 0, " + yamlNumber(c.cx) + ", 0, " + yamlNumber(c.fy) + ", " + yamlNumber(c.cy) +
         ", 0, 0, 1]";
}

void writeColourFiles(const std::filesystem::path& dir, const std::string& rgbName, const std::string& prefix,
                      const CameraFrame& frame) {
  const int depth = frame.image.sourceMax() > 255.0 ? CV_16U : CV_8U;
  std::vector<cv::Mat> bgr(3);
  frame.image.band(Band::Blue).convertTo(bgr[0], depth);
  frame.image.band(Band::Green).convertTo(bgr[1], depth);
  frame.image.band(Band::Red).convertTo(bgr[2], depth);
  cv::Mat rgb;
  cv::merge(bgr, rgb);
  io::writeImageAtomic(dir / rgbName, rgb);
  if (prefix.empty()) return;
  cv::Mat inst16;
  frame.instanceIds.convertTo(inst16, CV_16U);  // saturates above 65535
  io::writeImageAtomic(dir / (prefix + "_labels.png"), simOntology().colorize(frame.classIds));
  io::writeImageAtomic(dir / (prefix + "_class.png"), frame.classIds);
  io::writeImageAtomic(dir / (prefix + "_instance.png"), inst16);
  io::writeImageAtomic(dir / (prefix + "_depth.tiff"), frame.depth);
}

}  // namespace sylva::sim::detail
