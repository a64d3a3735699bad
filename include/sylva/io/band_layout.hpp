// Band layouts: which file and which channel holds each band role.
//
// A layout names the files an image is made of (its "file slots", e.g. {"image"} or {"rgb","nir"})
// and, for every band it provides, the slot and the channel index in OpenCV's decoded order
// (BGR for colour files: channel 0 = blue, 2 = red). Channels count after cv::imread with
// IMREAD_UNCHANGED, so a 4-channel PNG/TIFF is B,G,R,A-ordered by OpenCV: the "rgbn" layout reads
// red from channel 2, green 1, blue 0 and NIR from channel 3 (the alpha slot), which is how RGBN
// TIFFs written with the NIR plane last decode.
//
// Built-in layouts (layoutNames() lists them, `sylva --help` of any reading command too):
//   cwfid    one file; channels 0 and 2 = red (identical), channel 1 = NIR  (../shared/data/cwfid)
//   rgbn     one 4-channel file (8 or 16 bit): red, green, blue, NIR
//   rgb+nir  an RGB file plus a single-band NIR file
//   rgb      one RGB file, no NIR (RGB-only indices)
//   red+nir  a single-band red file plus a single-band NIR file
//   nir      one single-band NIR file
// Custom layouts are added with registerLayout().
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/band.hpp"
#include "sylva/core/multispectral_image.hpp"

namespace sylva::io {

struct BandSource {
  int slot = 0;     // index into BandLayout::slots
  int channel = 0;  // channel in the decoded file (OpenCV order)
};

// Two channels of one slot's file that the layout says hold the same band (cwfid stores red in
// channels 0 and 2). readImage checks them, so a file of another layout is an error, not a
// silently wrong band.
struct DuplicateChannels {
  int slot = 0;
  int first = 0;
  int second = 0;
};

struct BandLayout {
  std::string name;
  std::string description;
  std::vector<std::string> slots;      // one name per input file, e.g. {"rgb", "nir"}
  std::vector<int> slotChannels;       // channels each slot's file must have (1, 3 or 4)
  std::map<Band, BandSource> sources;  // bands this layout provides
  std::vector<DuplicateChannels> duplicates = {};  // must be equal within noise (see readImage)
};

// Throws sylva::Error("layout", "unknown layout 'x' (known: cwfid, rgbn, ...)").
const BandLayout& findLayout(std::string_view name);
std::vector<std::string> layoutNames();
// Adds or replaces a layout (not thread-safe against concurrent findLayout; call at start-up).
void registerLayout(BandLayout layout);

// Reads files.size() == layout.slots.size() files and assembles the image.
// - 8-bit files give sourceMax 255, 16-bit files 65535, float files 1.0; all files of one image
//   must share a depth and size.
// - Errors (sylva::Error, subject = the offending file): unreadable/corrupt file, wrong number of
//   channels for the slot, size differing from the first file, unsupported depth, wrong number of
//   files for the layout.
// - A one-band slot (slotChannels 1) also accepts a 3-channel file whose channels are identical
//   on every pixel (a grey image saved as RGB); a colour file there is an error. Multi-band slots
//   need exactly slotChannels channels. docs/formats.md has the full rules.
// - Duplicate channels (cwfid: 0 and 2) must agree within noise: mean |difference| at most 1 % of
//   full scale and at most 1 % of the pixels differing by more than 5 %; otherwise
//   Error(file, "... not the cwfid layout ...; a colour file fits --layout rgb"), because reading a
//   colour photo as cwfid would silently take green for NIR.
MultispectralImage readImage(const BandLayout& layout,
                             const std::vector<std::filesystem::path>& files);
inline MultispectralImage readImage(std::string_view layoutName,
                                    const std::vector<std::filesystem::path>& files) {
  return readImage(findLayout(layoutName), files);
}

// Decodes one file with IMREAD_UNCHANGED; throws sylva::Error(path, ...) when missing, empty,
// truncated or not an image. PNGs are checked structurally first (every chunk inside the file,
// valid CRCs, IHDR first, IEND reached), since OpenCV returns partly decoded truncated PNGs.
cv::Mat readImageFile(const std::filesystem::path& path);

}  // namespace sylva::io
