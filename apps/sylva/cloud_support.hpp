// Helpers shared by `sylva train structure`, `sylva classify cloud` and `sylva eval cloud`:
// dataset split defaults, reading and writing cloud model files, Ouster organisation, label
// rendering.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sylva/io/cloud_dataset.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/io/range_image.hpp"
#include "sylva/terrain/cloud_classifier.hpp"

namespace sylva::cli {

// "auto" -> train: Train for oakland, All otherwise; evaluate: Test for oakland, All otherwise.
io::CloudSplit resolveSplit(const std::string& text, const io::CloudDataset& ds, bool training);

// Azimuth sectors of an organised scan (--sectors N): column col of `cols` lies in sector
// col * N / cols; with split Train only even sectors count, with Test only odd ones, with All
// every sector. N = 0 means "no sectors" (everything counts).
bool columnInSplit(int col, int cols, int sectors, io::CloudSplit split);
// "auto" with sectors -> Train (training) / Test (evaluation); otherwise resolveSplit.
io::CloudSplit resolveSectorSplit(const std::string& text, int sectors, bool training);

// Asks glibc to serve large blocks from the heap and to keep freed memory (mallopt
// M_MMAP_THRESHOLD 256 MB, M_TRIM_THRESHOLD 1 GB), so a process classifying scan after scan
// reuses its buffers instead of faulting fresh pages in for every scan (page faults cost more
// than the features on a shared VM). Process-wide; call once before a classification loop.
void reuseFreedMemory();

// Reads a cloud model file and its companions (beside it) and rebuilds the classifier
// (terrain::loadCloudClassifier). Throws sylva::Error(path, ...) when the file's method differs
// from `method` (empty = any).
std::unique_ptr<terrain::CloudClassifier> loadCloudModel(const std::filesystem::path& path,
                                                         const std::string& method = "");
// Writes the model document at `path` and its companions beside it, as one unit (all or nothing).
void saveCloudModel(const terrain::CloudClassifier& classifier, const std::filesystem::path& path);

// Classifies a file-order cloud. With organise = Ouster64 the scan is organised first
// (io::ousterRangeImage) and the result mapped back to file order; `cellClass` (optional)
// receives the rows x cols class image (CV_32S, -1 = no point / unclassified).
terrain::CloudClassification classifyCloud(const terrain::CloudClassifier& model, const PointCloud& fileOrder,
                                           io::CloudLayout organise, cv::Mat* cellClass = nullptr);

// rows x cols class image -> BGR strip, each ring `rowScale` pixels tall; -1 black, -2 grey.
cv::Mat renderClassStrip(const cv::Mat& cellClass, const std::vector<cv::Vec3b>& colors, int rowScale);

// Per-cell class image of file-order per-point classes through an Ouster range image.
cv::Mat cellClassImage(const io::RangeImage& ri, const std::vector<int>& classOfPoint);

}  // namespace sylva::cli
