// All-or-nothing output of an item's products (DESIGN.md "Output and errors"): every file is
// written atomically (io/atomic_write.hpp); when one write fails, the files of the item already
// written are removed before the error propagates, so a bad item leaves nothing behind. Compute
// every product first, then hand the whole set to writeAllOrNothing.
#pragma once

#include <filesystem>
#include <functional>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace sylva::cli {

// One file of an item: its final path and how to write it there (atomically).
struct Product {
  std::filesystem::path path;
  std::function<void(const std::filesystem::path&)> write;
};

Product imageProduct(std::filesystem::path path, cv::Mat image);

void writeAllOrNothing(const std::vector<Product>& products);
// Images only.
void writeAllOrNothing(const std::vector<std::pair<std::filesystem::path, cv::Mat>>& images);

}  // namespace sylva::cli
