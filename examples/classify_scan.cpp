// Example 2: classify a lidar scan into the classes of a cloud model (structure: scatter / linear /
// surface, ch. 8; or the Lalonde baseline) trained with `sylva train structure`.
//
//   example_classify_scan MODEL.json DATASET_SPEC [ITEM_ID]
//
// The scan comes through the frame API (io/frame_dataset.hpp), e.g. rellis:DIR or
// semantickitti:DIR; without ITEM_ID the first item is used. Ouster scans stored column by column
// (RELLIS) are organised into their 64 x 2048 range image first, which grid-window models need.
// Prints the share of each class and, when the scan has labels, the agreement with them through
// the model's label grouping.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sylva/core/error.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/io/sweep_range_image.hpp"
#include "sylva/terrain/cloud_classifier.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s MODEL.json DATASET_SPEC [ITEM_ID]\n", argv[0]);
    return 2;
  }
  try {
    // Any cloud model (structure or lalonde): the document and its companion files beside it.
    const std::filesystem::path modelPath(argv[1]);
    const std::unique_ptr<sylva::terrain::CloudClassifier> model = sylva::terrain::loadCloudClassifier(
        sylva::io::readJsonFile(modelPath),
        [&](const std::string& name) { return sylva::io::readFileBytes(modelPath.parent_path() / name); },
        modelPath.string());

    // List the dataset (file names only), pick the item, load only its lidar and point labels.
    const sylva::io::FrameDataset dataset = sylva::io::openFrameDataset(argv[2]);
    const sylva::io::FrameItem* item = &dataset.items.front();
    if (argc == 4) {
      item = nullptr;
      for (const auto& candidate : dataset.items)
        if (candidate.id == argv[3]) item = &candidate;
      if (item == nullptr) throw sylva::Error(argv[3], "no such item in " + dataset.spec);
    }
    const sylva::Frame frame = sylva::io::loadFrame(dataset, *item, sylva::Sensor::Lidar | sylva::Sensor::Truth);
    const sylva::LidarSweep* scan = frame.scan();
    if (scan == nullptr) throw sylva::Error(item->id, "item has no lidar scan");

    sylva::PointCloud cloud = scan->cloud;
    if (scan->order == sylva::ScanOrder::OusterColumnMajor) cloud = sylva::io::rangeImageOf(*scan).organised;

    const sylva::terrain::CloudClassification result = model->classify(cloud);
    const auto& names = result.classNames;
    std::vector<std::size_t> count(names.size(), 0);
    std::size_t agree = 0, scored = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const int c = result.classOfPoint[i];
      if (c < 0) continue;  // no return / no decision
      ++count[static_cast<std::size_t>(c)];
      if (!cloud.hasLabels()) continue;
      const int truth = model->grouping().classOf(cloud.labels[i]);
      if (truth < 0) continue;  // ignored or unmapped ids are not scored
      ++scored;
      agree += truth == c ? 1 : 0;
    }
    std::size_t total = 0;
    for (std::size_t n : count) total += n;
    std::printf("%s %s: %zu points classified in %.0f ms\n", dataset.kind.c_str(), item->id.c_str(), total,
                result.timings.totalMs());
    for (std::size_t c = 0; c < names.size(); ++c)
      std::printf("  %-10s %6.1f %%\n", names[c].c_str(), total ? 100.0 * count[c] / total : 0.0);
    if (scored > 0) std::printf("  agreement with the labels: %.1f %% of %zu points\n", 100.0 * agree / scored, scored);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva: error: %s\n", e.what());
    return 1;
  }
}
