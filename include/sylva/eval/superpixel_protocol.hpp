// The evaluation protocol of §6.5 / Table 6.1: score a vegetation mask per superpixel, not per
// pixel, and report TP / TN rates per lighting group.
//
// The dissertation over-segments each colour image with Felzenszwalb–Huttenlocher, labels every
// superpixel by hand as vegetation (positive) or not (negative), and counts correct / incorrect
// positive and negative superpixels. We derive the superpixel labels from a pixel truth mask:
//
// Majority rule (per superpixel S, counting only pixels with label >= 0 and valid != 0):
//   truth(S)      = vegetation  when  #truth-vegetation pixels * 2 >  #counted pixels
//                 = other       when  #truth-vegetation pixels * 2 <  #counted pixels
//                 = tie         when  exactly half: S is EXCLUDED from the confusion and counted in
//                                     truthTies (its label is ambiguous, no answer can be right)
//   predicted(S)  = vegetation  when  #predicted-vegetation pixels * 2 > #counted pixels
//                 = other       otherwise — an exact half is NOT vegetation (a detector must cover
//                               a strict majority of a superpixel to claim it); counted in
//                               predictionTies
//   Superpixels without a counted pixel are skipped (counted in `empty`).
// Every superpixel weighs 1, whatever its size — the dissertation counts samples.
//
// Superpixels: evaluationSuperpixels() segments the colour image (red, green, blue when all three
// exist, else every band present — e.g. red + NIR for CWFID) on values rescaled to 8-bit digital
// numbers (value * 255 / sourceMax), so k means the same for 8- and 16-bit files. Defaults: F&H's
// sigma 0.5, k 300, minSize 100 pixels, 4-connectivity. The same superpixels serve every method
// of a run: they depend on the image only.
//
// Masks: CV_8UC1, non-zero = vegetation; labels CV_32SC1 (-1 = no superpixel). Sizes must match
// (sylva::Error otherwise). Complexity O(pixels + superpixels).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/segmentation.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/eval/vegetation_report.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::eval {

enum class Protocol { Pixel, Superpixel };
std::string_view protocolName(Protocol p) noexcept;  // "pixel", "superpixel"
std::optional<Protocol> parseProtocol(std::string_view name) noexcept;

struct SuperpixelProtocolParams {
  segmentation::ImageParams segmentation;  // sigma 0.5, k 300, minSize 100, 4-connectivity
  void validate() const;                   // throws sylva::Error("superpixel.<field>", ...)
};
nlohmann::json toJson(const SuperpixelProtocolParams& p);

// Superpixels of the image's colour bands (see above).
Segmentation evaluationSuperpixels(const MultispectralImage& image, const SuperpixelProtocolParams& p = {});

// The truth side of the protocol for one image: majority truth label per superpixel, computed
// once and reused for every method.
class SuperpixelTruth {
 public:
  // labels CV_32SC1 with ids in [0, regionCount) or -1; truth CV_8UC1; valid optional CV_8UC1.
  // regionCount <= 0: taken as max label + 1.
  SuperpixelTruth(const cv::Mat& labels, int regionCount, const cv::Mat& truth, const cv::Mat& valid = {});

  struct Score {
    BinaryConfusion confusion;  // counts of superpixels
    int predictionTies = 0;     // superpixels predicted exactly half vegetation (-> negative)
  };
  // Throws sylva::Error("mask", ...) on a size or type mismatch.
  Score score(const cv::Mat& predicted) const;

  int regions() const noexcept { return static_cast<int>(truth_.size()); }
  int positives() const noexcept { return positives_; }
  int negatives() const noexcept { return negatives_; }
  int truthTies() const noexcept { return ties_; }
  int empty() const noexcept { return empty_; }
  // Per superpixel: 1 vegetation, 0 other, -1 excluded (tie or empty).
  const std::vector<std::int8_t>& labels() const noexcept { return truth_; }

 private:
  cv::Mat labels_, valid_;
  std::vector<std::int8_t> truth_;
  std::vector<int> counted_;  // counted pixels per superpixel
  int positives_ = 0, negatives_ = 0, ties_ = 0, empty_ = 0;
};

// Table 6.1: rows = truth (Pos, Neg), columns per group = predicted (Pos %, Neg %), from the
// pooled confusion of each group. One entry per method, in the order given.
struct MethodReport {
  std::string name;
  VegetationReport report;
};

// Columns: the lighting groups of Table 6.1 that occur (good, under-exposure, over-exposure,
// shining, shadow, in that order), then any other group in first-seen order, then "all".
std::vector<std::string> tableGroups(const std::vector<MethodReport>& methods);

// {"groups": [...], "methods": [{"name", "cells": {"<group>": {"positives", "negatives", "tpr",
//  "fnr", "fpr", "tnr"}}}]}; rates are fractions, null when the group has no positive (negative).
nlohmann::json lightingTableJson(const std::vector<MethodReport>& methods);
// Fixed-width text in the layout of Table 6.1 (percent, 2 decimals; "-" for undefined); `unit`
// ("superpixels", "pixels") goes into the caption together with the sample counts.
std::string formatLightingTable(const std::vector<MethodReport>& methods, const std::string& unit);

}  // namespace sylva::eval
