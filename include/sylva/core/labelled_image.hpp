// LabelledImage — one training sample of an image method: the image, its truth mask and the id
// that errors name. LabelledImages — a training set loaded on demand (ids + load(i)), so learners
// that stream through the set hold one sample per thread, and methods never see files: io (or a
// caller) turns a dataset into a loader (io::labelledImages), tests pass samples in memory.
//
// Contract
// - truth: CV_8UC1 of image.size(), non-zero = the positive class (vegetation); empty = the
//   sample has no truth (learners throw Error(id, ...) for it).
// - load(i) for i < size() returns sample i with id == ids[i]; it may be called from several
//   threads at once (each call returns its own sample) and may throw sylva::Error naming a file.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "sylva/core/multispectral_image.hpp"

namespace sylva {

struct LabelledImage {
  std::string id;
  MultispectralImage image;
  cv::Mat truth;
};

struct LabelledImages {
  std::vector<std::string> ids;
  std::function<LabelledImage(std::size_t)> load;

  std::size_t size() const noexcept { return ids.size(); }
  bool empty() const noexcept { return ids.empty(); }
  // Samples already in memory (copied out on each load: images share their pixels).
  static LabelledImages of(std::vector<LabelledImage> samples);
};

}  // namespace sylva
