// RemissionClassifier — the laser-remission vegetation baseline of Wurm et al. 2009 ("Improving
// robot navigation in structured outdoor environments by identifying vegetation from laser data",
// IROS; dissertation Table 3.2): each lidar point is classified from its remission (the scanner's
// intensity) and its range alone, with an RBF SVM (C and gamma grid-searched as for the fusion
// classifier). Range is a feature because remission falls with distance and incidence.
//
// Contract
// - Input: a Frame with a camera, a scan with intensity and calibration.rig (attachRig), as for
//   FusionClassifier. Only the points the camera sees (calibration::projectCloud, z-buffer kept)
//   are trained on and classified: the truth of a point is the camera's vegetation truth at its
//   pixel (PixelTruth::vegetation), so both classifiers are scored on the same points.
// - Training: per class at most maxSamplesPerClass points drawn uniformly (std::mt19937_64(seed))
//   from all training frames.
// - Output: per scan point 2 = vegetation, 1 = other, 0 = unknown (not visible in the camera) —
//   FusionResult::pointLabels' convention.
// - classify() is const and thread-safe. Errors: sylva::Error naming the frame for a missing
//   camera / scan / rig / truth or a scan without intensity; Error("remission.<field>") for params.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sylva/core/frame.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/ml/grid_search.hpp"

namespace sylva::vegetation {

struct RemissionParams {
  int maxSamplesPerClass = 1000;
  std::uint64_t seed = 1;
  ml::GridSearchParams grid{{-1, 11, 2}, {-7, 3, 2}, 3, 1, ml::CvMetric::BalancedAccuracy, true};

  static const ParamTable<RemissionParams>& table();
  void validate(const std::string& prefix = "remission") const;
};

class RemissionClassifier {
 public:
  static RemissionClassifier train(const std::vector<Frame>& frames, const RemissionParams& params = {});
  // Per point 2 vegetation, 1 other, 0 not visible in the camera.
  std::vector<std::uint8_t> classify(const Frame& frame) const;

  const ml::GridSearchResult& gridSearch() const noexcept;
  std::size_t trainingPoints() const noexcept;

  RemissionClassifier(RemissionClassifier&&) noexcept;
  RemissionClassifier& operator=(RemissionClassifier&&) noexcept;
  ~RemissionClassifier();

 private:
  struct Model;
  explicit RemissionClassifier(std::unique_ptr<Model> model);
  std::unique_ptr<Model> model_;
};

// The camera's vegetation truth at each visible point's pixel: 2 vegetation, 1 other, 0 not
// visible (the scoring companion of pointLabels). Throws like classify().
std::vector<std::uint8_t> visiblePointTruth(const Frame& frame);

}  // namespace sylva::vegetation
