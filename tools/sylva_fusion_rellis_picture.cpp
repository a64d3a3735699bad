// sylva_fusion_rellis_picture — docs/images/fusion_rellis.png: the fusion classifier on the
// RELLIS-3D frame with the split of tests/vegetation/fusion_rellis_test.cpp (trained on the truth
// of the left half of the image, shown on the whole frame), the camera image with the result
// coloured against the truth inside the image of interest:
//   green = vegetation found, red = false vegetation, blue = vegetation missed, uncoloured =
//   correct other; outside the image of interest (unknown) darkened; a white line at the split.
//
//   build/bin/sylva_fusion_rellis_picture ../shared/data/rellis3d-example docs/images/fusion_rellis.png [--width 640]
#include <cstdio>
#include <exception>
#include <string>

#include <opencv2/imgproc.hpp>

#include "sylva/calibration/rig.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/vegetation/fusion_classifier.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: sylva_fusion_rellis_picture RELLIS_DIR OUT.png [--width PX]\n");
    return 64;
  }
  try {
    const int width = argc >= 5 && std::string(argv[3]) == "--width" ? std::stoi(argv[4]) : 640;
    const sylva::io::FrameDataset ds = sylva::io::openFrameDataset(std::string("rellis:") + argv[1]);
    using sylva::Sensor;
    sylva::Frame f = sylva::io::loadFrame(ds, ds.items.at(0),
                                          Sensor::Camera | Sensor::Lidar | Sensor::Calibration | Sensor::Truth);
    sylva::calibration::attachRig(f);
    const sylva::io::LabelGrouping g = sylva::io::builtinGrouping("rellis-vegetation");
    const sylva::io::GroupedPixels grouped = sylva::io::groupPixels(f.camera()->truth->classes, g, 0);
    const cv::Mat veg = grouped.mask, valid = grouped.counted;
    f.cameras.front().truth->vegetation = veg;
    const int half = veg.cols / 2;
    cv::Mat left = valid.clone();
    left.colRange(half, veg.cols).setTo(0);
    const auto model = sylva::vegetation::FusionClassifier::train({f}, {}, {left});
    const sylva::vegetation::FusionResult r = model.classify(f);
    const sylva::MultispectralImage& img = f.camera()->image;
    std::vector<cv::Mat> bgr = {img.band(sylva::Band::Blue), img.band(sylva::Band::Green), img.band(sylva::Band::Red)};
    cv::Mat picture;
    cv::merge(bgr, picture);
    picture.convertTo(picture, CV_8UC3, 255.0 / img.sourceMax());
    for (int y = 0; y < picture.rows; ++y)
      for (int x = 0; x < picture.cols; ++x) {
        cv::Vec3b& px = picture.at<cv::Vec3b>(y, x);
        if (r.known.at<std::uint8_t>(y, x) == 0) {
          px /= 3;
          continue;
        }
        if (valid.at<std::uint8_t>(y, x) == 0) continue;
        const bool p = r.mask.at<std::uint8_t>(y, x) != 0, t = veg.at<std::uint8_t>(y, x) != 0;
        if (!p && !t) continue;
        const cv::Vec3b tint = p && t ? cv::Vec3b(0, 200, 0) : (p ? cv::Vec3b(0, 0, 230) : cv::Vec3b(230, 60, 0));
        for (int k = 0; k < 3; ++k) px[k] = static_cast<std::uint8_t>((px[k] + 2 * tint[k]) / 3);
      }
    cv::line(picture, {half, 0}, {half, picture.rows - 1}, cv::Scalar(255, 255, 255), 3);
    cv::Mat small;
    cv::resize(picture, small, cv::Size(width, picture.rows * width / picture.cols), 0, 0, cv::INTER_AREA);
    sylva::io::writeImageAtomic(argv[2], small);
    std::printf("wrote %s (%dx%d)\n", argv[2], small.cols, small.rows);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva_fusion_rellis_picture: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
