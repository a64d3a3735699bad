// Dataset items -> labelled images. Contract: include/sylva/io/labelled_images.hpp.
#include "sylva/io/labelled_images.hpp"

#include <memory>
#include <utility>

namespace sylva::io {

LabelledImages labelledImages(std::vector<DatasetItem> items) {
  LabelledImages out;
  for (const DatasetItem& item : items) out.ids.push_back(item.id);
  auto held = std::make_shared<const std::vector<DatasetItem>>(std::move(items));
  out.load = [held](std::size_t i) {
    const DatasetItem& item = held->at(i);
    LabelledImage s{item.id, loadItemImage(item), {}};
    if (!item.truth.empty()) s.truth = loadItemTruth(item, s.image.size());
    return s;
  };
  return out;
}

}  // namespace sylva::io
