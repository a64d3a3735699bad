// weednet:<dir> dataset kind (weednet_dataset.hpp).
#include "sylva/io/weednet_dataset.hpp"

#include <algorithm>
#include <regex>
#include <string>
#include <system_error>

#include "sylva/core/error.hpp"

namespace sylva::io {

namespace fs = std::filesystem;

Dataset openWeednet(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string(), fs::exists(dir, ec) ? "not a folder" : "folder not found");
  const fs::path images = dir / "images";
  if (!fs::is_directory(images, ec)) throw Error(images.string(), "folder not found (expected images/NNNN_rgb_<kind>.png)");
  const fs::path labels = dir / "labels";
  const bool haveLabels = fs::is_directory(labels, ec);

  Dataset ds;
  ds.kind = "weednet";
  ds.root = dir;
  static const std::regex kImageName(R"(([0-9]+)_rgb_([A-Za-z0-9]+)\.png)");
  for (const fs::directory_entry& entry : fs::directory_iterator(images, ec)) {
    std::smatch match;
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, match, kImageName)) continue;
    DatasetItem item;
    item.id = match[2].str() + "_" + match[1].str();
    item.layout = "rgb";
    item.files = {entry.path()};
    if (haveLabels) item.truth = labels / (match[1].str() + "_" + match[2].str() + ".png");
    item.truthEncoding = TruthEncoding::VegIsNonzero;
    ds.items.push_back(std::move(item));
  }
  if (ec) throw Error(images.string(), "cannot list folder: " + ec.message());
  if (ds.items.empty()) throw Error(images.string(), "no images found (expected NNNN_rgb_<kind>.png)");
  std::sort(ds.items.begin(), ds.items.end(), [](const DatasetItem& a, const DatasetItem& b) { return a.id < b.id; });
  return ds;
}

}  // namespace sylva::io
