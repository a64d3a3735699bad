// Example 3: run on a simulator frame through the frame API.
//
//   sylva synth scene --sensors camera,lidar,multicam --frames 1 --size 320x240 --out run
//   example_sim_frame sim:run [METHOD]
//
// Loads the first frame with every sensor it has and, because the simulator knows the truth,
// scores three things against it: a vegetation detector (METHOD, a detector spec, default
// index:ndvi@0.3) on the R, G, B, NIR camera (IoU), the PMD four-phase decoding of the MultiCam
// (median distance error against the exact range, inside the unambiguous range), and the lidar's
// point classes (share of vegetation returns).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "sylva/calibration/pmd.hpp"
#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/vegetation/detector.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s sim:DIR [METHOD]\n", argv[0]);
    return 2;
  }
  try {
    const sylva::io::FrameDataset dataset = sylva::io::openFrameDataset(argv[1]);
    const sylva::Frame frame = sylva::io::loadFrame(dataset, dataset.items.front());
    std::printf("frame %s holds %s\n", frame.id.c_str(), sylva::toString(frame.sensors()).c_str());

    // Camera: detect vegetation, score it against the simulator's vegetation truth.
    if (const sylva::CameraImage* cam = frame.camera("camera"); cam != nullptr && cam->truth) {
      const auto detector = sylva::vegetation::makeDetector(argc == 3 ? argv[2] : "index:ndvi@0.3");
      const cv::Mat mask = detector->detect(cam->image).mask;
      const sylva::eval::BinaryConfusion c = sylva::eval::comparePixels(mask, cam->truth->vegetation, cv::Mat());
      std::printf("  camera %dx%d: %s vegetation IoU %.3f\n", cam->image.cols(), cam->image.rows(),
                  detector->name().c_str(), c.iou());
    }

    // MultiCam PMD: decode the four phase samples (eq. 2.7-2.10) and compare with the exact range.
    if (frame.pmd && frame.pmd->truth) {
      const sylva::PmdSamples& pmd = *frame.pmd;
      const auto decoded = sylva::calibration::decodePmd(pmd.samples[0], pmd.samples[1], pmd.samples[2],
                                                         pmd.samples[3], pmd.modulationHz);
      const double ambiguity = sylva::calibration::pmdAmbiguityRangeM(pmd.modulationHz);
      std::vector<float> errors;
      for (int y = 0; y < decoded.distance.rows; ++y)
        for (int x = 0; x < decoded.distance.cols; ++x) {
          const float truth = pmd.truth->rangeTruth.at<float>(y, x);
          if (!std::isfinite(truth) || truth >= ambiguity || pmd.valid.at<uchar>(y, x) == 0) continue;
          errors.push_back(std::abs(decoded.distance.at<float>(y, x) - truth));
        }
      // The median: mixed pixels at depth edges and weak far returns have large errors by design.
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      std::printf("  pmd %dx%d at %.0f MHz: median |distance - truth| %.3f m over %zu valid pixels within %.2f m\n",
                  pmd.size().width, pmd.size().height, pmd.modulationHz / 1e6,
                  errors.empty() ? NAN : errors[errors.size() / 2], errors.size(), ambiguity);
    }

    // Lidar: point classes come with the frame's class table.
    if (const sylva::LidarSweep* scan = frame.scan(); scan != nullptr && scan->cloud.hasLabels() && scan->ontology) {
      std::size_t vegetation = 0;
      for (std::uint32_t id : scan->cloud.labels) {
        const sylva::OntologyClass* c = scan->ontology->find(static_cast<int>(id));
        if (c != nullptr && (c->name == "grass" || c->name == "bush" || c->name == "tree_canopy")) ++vegetation;
      }
      std::printf("  lidar: %zu points, %.1f %% on vegetation\n", scan->cloud.size(),
                  100.0 * vegetation / static_cast<double>(scan->cloud.size()));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva: error: %s\n", e.what());
    return 1;
  }
}
