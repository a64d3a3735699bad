// Dataset splits: one spec string (what `--split` takes) and one rule set for every dataset kind.
//
// Contract
// - Spec grammar:  PART [ '@' UNIT ]   or   subset=NAME
//     PART  all | train | test
//     UNIT  item           (default) item i of the sorted item list is train when i is even, test
//                          when odd — the rule the cloud datasets always used (CloudSplit)
//           group | seed   groups (item.group: the simulator run folder, i.e. one preset + seed;
//                          the SemanticKITTI sequence; the CamVid clip prefix; otherwise the item
//                          id) sorted by name, group g train when g is even: frames of one run or
//                          drive never straddle train and test. "seed" is a synonym of "group".
//           sectors=N      every item is kept; inside an item, lidar points split by azimuth
//                          sector (N >= 2 equal sectors; sector s is train when s is even). The
//                          sector of an organised cloud's column c (of cols) is c * N / cols; of
//                          an unorganised point, floor(frac(0.5 - atan2(y, x) / 2 pi) * N) — the
//                          same sector for the same azimuth whenever N divides cols (the column
//                          convention of io/range_image.hpp).
//     subset=NAME          items whose dataset subset is NAME (CamVid's train / val / test folders)
//   Whitespace is not allowed; names are lower case. "all" with any unit keeps everything.
// - Every function is pure: the same items in give the same split out, whatever the kind.
// - Errors: sylva::Error("split", "...") naming what is wrong with the spec; splitting a dataset by
//   a subset no item has is an error listing the subsets present.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/point_cloud.hpp"

namespace sylva::io {

enum class SplitPart { All, Train, Test };
enum class SplitUnit { Item, Group, Sector, Subset };

struct SplitSpec {
  SplitPart part = SplitPart::All;
  SplitUnit unit = SplitUnit::Item;
  int sectors = 0;     // Sector unit: N >= 2
  std::string subset;  // Subset unit: the subset name
  // True when the split keeps whole items only (no per-point selection needed).
  bool itemLevel() const noexcept { return unit != SplitUnit::Sector || part == SplitPart::All; }
};

SplitSpec parseSplitSpec(std::string_view text);
std::string toString(const SplitSpec& spec);  // canonical form, parseSplitSpec(toString(s)) == s

// Positions (into the sorted item list) of the items the spec keeps. `groups` and `subsets` are
// per item (same length as the item count; an empty group counts as the item's own group, ranked
// after the named groups in item order; an empty subset as no subset).
std::vector<std::size_t> splitPositions(const std::vector<std::string>& groups,
                                        const std::vector<std::string>& subsets, const SplitSpec& spec);

// Azimuth sector of a direction (radians, atan2(y, x)) and of an organised column, as above.
int azimuthSector(double azimuthRad, int sectors) noexcept;
int columnSector(int col, int cols, int sectors) noexcept;
bool sectorInSplit(int sector, SplitPart part) noexcept;

// Per point 1 = the point belongs to the split, 0 = not. Item-level specs give all ones. A sector
// spec uses the column of organised clouds and the azimuth of each point otherwise (invalid
// points of organised clouds get their column's sector all the same).
std::vector<std::uint8_t> pointSplitMask(const PointCloud& cloud, const SplitSpec& spec);

}  // namespace sylva::io
