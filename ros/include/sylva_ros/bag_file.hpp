// Bags written as one unit: the DESIGN rule "every write is atomic" for rosbag files.
//
// writeBagAtomically(path, fill): opens "<path>.partial" for writing (rosbag::bagmode::Write, no
// compression unless `compression` says so), calls fill(bag), closes it and renames it to `path`.
// If fill or the bag throws, the partial file is removed and the exception propagates, so `path`
// is either the complete new bag or untouched. rosbag's own errors (rosbag::BagException) are
// rethrown as sylva::Error(path, what).
#pragma once

#include <rosbag/bag.h>

#include <filesystem>
#include <functional>

namespace sylva::ros1 {

void writeBagAtomically(const std::filesystem::path& path, const std::function<void(rosbag::Bag&)>& fill,
                        rosbag::compression::CompressionType compression = rosbag::compression::Uncompressed);

}  // namespace sylva::ros1
