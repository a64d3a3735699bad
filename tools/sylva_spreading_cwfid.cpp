// sylva_spreading_cwfid — pixel IoU of the spreading detector on a dataset with truth (the number
// docs/methods.md reports for CWFID), per image, mean and pooled.
//
//   build/bin/sylva_spreading_cwfid DATASET [--params P.json] [--set key=value ...]
//                                   [--subset all|even|odd] [--verbose]
//
// DATASET is any dataset spec (cwfid:DIR, csv:FILE, synthetic:DIR). --subset picks items by
// position in the sorted item list (even = 0, 2, 4, ...), for train/test splits.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/eval/binary_metrics.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

int main(int argc, char** argv) {
  using namespace sylva;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DATASET [--params P.json] [--set key=value ...] [--subset all|even|odd] [--verbose]\n", argv[0]);
    return 1;
  }
  try {
    const io::Dataset ds = io::openDataset(argv[1]);
    vegetation::SpreadingParams p;
    std::string subset = "all";
    bool verbose = false;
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
      } else if (arg == "--verbose") {
        verbose = true;
      } else {
        throw Error(arg, "unknown argument");
      }
    }
    const vegetation::SpreadingDetector det(p);
    eval::BinaryConfusion pooled;
    double sumIou = 0.0, sumMs = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < ds.items.size(); ++i) {
      if ((subset == "even" && i % 2) || (subset == "odd" && !(i % 2))) continue;
      const io::DatasetItem& item = ds.items[i];
      const MultispectralImage img = io::loadItemImage(item);
      const cv::Mat truth = io::loadItemTruth(item, img.size());
      const vegetation::SpreadingResult r = det.detect(img);
      const eval::BinaryConfusion c = eval::comparePixels(r.mask, truth);
      pooled += c;
      sumIou += c.iou();
      sumMs += r.ms.total;
      ++n;
      if (verbose)
        std::printf("%s iou %.4f P %.3f R %.3f seedIou %.4f it %d c %.1f segments %d ms %.1f\n", item.id.c_str(), c.iou(), c.precision(), c.recall(),
                    eval::comparePixels(r.seedMask, truth).iou(), r.iterations, r.spreadScaleUsed,
                    r.superpixels.count, r.ms.total);
    }
    std::printf("images %d mean_iou %.4f pooled_iou %.4f mean_ms %.1f\n", n, n ? sumIou / n : 0.0, pooled.iou(),
                n ? sumMs / n : 0.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
