// weednet:<dir> — the weedNet "Scientifica" RGB plant images (Sa et al., RA-L 2018) as a dataset.
//
// Layout read: <dir>/images/NNNN_rgb_<kind>.png (640x480 RGB, layout "rgb") with truth
// <dir>/labels/NNNN_<kind>.png (8-bit, 0 = background, 1 = crop, 2 = weed; vegetation = label > 0,
// TruthEncoding::VegIsNonzero). <kind> is any name ("crop", "weed"); item id "<kind>_NNNN", items
// sorted by id — so all crop images come first, and `--split even|odd` (every other item) puts
// crop 0, 2, 4, ... with weed 1, 3, ... (13 crop + weed images of 26) in one half, the rest in the
// other: both halves hold both kinds and no image is in both. Without a labels/ folder the items have no truth (detection still works); with
// one, a missing label file is reported when that item's truth is loaded.
// Throws sylva::Error(<dir or dir/images>, ...) when a folder is missing or holds no image.
#pragma once

#include <filesystem>

#include "sylva/io/dataset.hpp"

namespace sylva::io {

Dataset openWeednet(const std::filesystem::path& dir);

}  // namespace sylva::io
