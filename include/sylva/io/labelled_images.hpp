// Dataset items as a training set of labelled images (core/labelled_image.hpp): the adapter that
// lets learners take samples instead of files.
//
// Contract: labelledImages(items) has one entry per item, in order, with the item's id; load(i)
// reads the item's image (loadItemImage) and, when the item names a truth mask, its truth
// (loadItemTruth at the image's size); an item without truth gives an empty truth. Errors are
// the readers' (sylva::Error naming the file). Thread-safe: the items are copied in.
#pragma once

#include <vector>

#include "sylva/core/labelled_image.hpp"
#include "sylva/io/dataset.hpp"

namespace sylva::io {

LabelledImages labelledImages(std::vector<DatasetItem> items);

}  // namespace sylva::io
