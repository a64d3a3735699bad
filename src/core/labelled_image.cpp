// In-memory training sets. Contract: include/sylva/core/labelled_image.hpp.
#include "sylva/core/labelled_image.hpp"

#include <memory>
#include <utility>

namespace sylva {

LabelledImages LabelledImages::of(std::vector<LabelledImage> samples) {
  LabelledImages out;
  for (const LabelledImage& s : samples) out.ids.push_back(s.id);
  auto held = std::make_shared<const std::vector<LabelledImage>>(std::move(samples));
  out.load = [held](std::size_t i) { return held->at(i); };
  return out;
}

}  // namespace sylva
