// sylva_spreading_cwfid — pixel IoU of the spreading detector on a dataset with truth (the number
// docs/methods.md reports for CWFID), per image, mean and pooled.
//
//   build/bin/sylva_spreading_cwfid DATASET [--params P.json] [--set key=value ...]
//                                   [--subset all|even|odd] [--limit N] [--verbose] [--stages]
//
// --stages: also the mean share of the truth's vegetation pixels that each stage holds — seeds,
// SRbS and VbS of the last round, the final mask — and the final precision: which stage loses
// the plants (docs/methods.md "Clipped bands, shadows and sun patches").
//
// DATASET is any dataset spec (cwfid:DIR, csv:FILE, synthetic:DIR). --subset picks items by
// position in the sorted item list (even = 0, 2, 4, ...), for train/test splits.
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/spectral/threshold.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

int main(int argc, char** argv) {
  using namespace sylva;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DATASET [--params P.json] [--set key=value ...] [--subset all|even|odd] [--limit N] [--verbose] [--stages]\n", argv[0]);
    return 1;
  }
  try {
    const io::Dataset ds = io::openDataset(argv[1]);
    vegetation::SpreadingParams p;
    std::string subset = "all";
    bool verbose = false;
    bool stages = false;
    double stageSum[5] = {0.0, 0.0, 0.0, 0.0, 0.0};  // recall of seeds, SRbS, VbS, mask; precision
    int limit = 1 << 30;
    bool oracle = false;  // only the per-image best NDVI threshold (an upper bound for thresholds)
    std::string dump;  // folder for error maps: green TP, red FP, blue FN
    double ndviT = std::nan("");  // also report the fixed-threshold NDVI baseline
    for (int a = 2; a < argc; ++a) {
      const std::string arg = argv[a];
      if (arg == "--params" && a + 1 < argc) {
        p = vegetation::loadSpreadingParams(argv[++a], p);
      } else if (arg == "--set" && a + 1 < argc) {
        const std::string kv = argv[++a];
        const auto eq = kv.find('=');
        if (eq == std::string::npos) throw Error("--set", "expected key=value, got '" + kv + "'");
        p.applyOverride(kv.substr(0, eq), kv.substr(eq + 1));
      } else if (arg == "--subset" && a + 1 < argc) {
        subset = argv[++a];
      } else if (arg == "--limit" && a + 1 < argc) {
        limit = std::stoi(argv[++a]);
      } else if (arg == "--ndvi" && a + 1 < argc) {
        ndviT = std::stod(argv[++a]);
      } else if (arg == "--dump" && a + 1 < argc) {
        dump = argv[++a];
      } else if (arg == "--oracle") {
        oracle = true;
      } else if (arg == "--stages") {
        stages = true;
      } else if (arg == "--verbose") {
        verbose = true;
      } else {
        throw Error(arg, "unknown argument");
      }
    }
    const vegetation::SpreadingDetector det(p);
    eval::BinaryConfusion pooled, baseline;
    double sumBase = 0.0;
    double sumIou = 0.0, sumMs = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < ds.items.size(); ++i) {
      if ((subset == "even" && i % 2) || (subset == "odd" && !(i % 2))) continue;
      if (n >= limit) break;
      const io::DatasetItem& item = ds.items[i];
      const MultispectralImage img = io::loadItemImage(item);
      const cv::Mat truth = io::loadItemTruth(item, img.size());
      if (oracle) {
        const cv::Mat nd = spectral::computeIndex(spectral::IndexKind::Ndvi, img);
        double best = 0.0, bestT = 0.0;
        for (int k = 5; k <= 60; ++k) {
          const double iou = eval::comparePixels(spectral::thresholdMask(nd, k * 0.01), truth).iou();
          if (iou > best) best = iou, bestT = k * 0.01;
        }
        std::printf("%s oracle t %.2f iou %.4f\n", item.id.c_str(), bestT, best);
        sumIou += best;
        ++n;
        continue;
      }
      const vegetation::SpreadingResult r = det.detect(img);
      const eval::BinaryConfusion c = eval::comparePixels(r.mask, truth);
      pooled += c;
      if (!dump.empty()) {
        cv::Mat err(truth.size(), CV_8UC3, cv::Scalar(0, 0, 0));
        err.setTo(cv::Scalar(0, 160, 0), r.mask & truth);
        err.setTo(cv::Scalar(0, 0, 255), r.mask & ~truth);
        err.setTo(cv::Scalar(255, 0, 0), ~r.mask & truth);
        io::writeImageAtomic(std::filesystem::path(dump) / (item.id + "_err.png"), err);
      }
      sumIou += c.iou();
      sumMs += r.ms.totalMs();
      if (stages) {
        stageSum[0] += eval::comparePixels(r.seedMask, truth).recall();
        stageSum[1] += eval::comparePixels(r.spectralMask, truth).recall();
        stageSum[2] += eval::comparePixels(r.visionMask, truth).recall();
        stageSum[3] += c.recall();
        stageSum[4] += c.precision();
      }
      ++n;
      if (std::isfinite(ndviT)) {
        const cv::Mat nd = spectral::computeIndex(spectral::IndexKind::Ndvi, img);
        const eval::BinaryConfusion b = eval::comparePixels(spectral::thresholdMask(nd, ndviT), truth);
        baseline += b;
        sumBase += b.iou();
        if (verbose)
          std::printf("%s ndvi>=%.3f iou %.4f P %.3f R %.3f\n", item.id.c_str(), ndviT, b.iou(), b.precision(), b.recall());
      }
      if (verbose)
        std::printf("%s iou %.4f P %.3f R %.3f seedIou %.4f it %d c %.1f segments %d ms %.1f\n", item.id.c_str(), c.iou(), c.precision(), c.recall(),
                    eval::comparePixels(r.seedMask, truth).iou(), r.iterations, r.spreadScaleUsed,
                    r.superpixels.count, r.ms.totalMs());
    }
    std::printf("images %d mean_iou %.4f pooled_iou %.4f mean_ms %.1f\n", n, n ? sumIou / n : 0.0, pooled.iou(),
                n ? sumMs / n : 0.0);
    if (stages && n)
      std::printf("stages: recall seeds %.3f srbs %.3f vbs %.3f mask %.3f, mask precision %.3f\n", stageSum[0] / n,
                  stageSum[1] / n, stageSum[2] / n, stageSum[3] / n, stageSum[4] / n);
    if (std::isfinite(ndviT))
      std::printf("baseline ndvi>=%.3f mean_iou %.4f pooled_iou %.4f\n", ndviT, n ? sumBase / n : 0.0, baseline.iou());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
