// Split specs and split rules. Contract: include/sylva/io/split.hpp.
#include "sylva/io/split.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>

#include "sylva/core/error.hpp"

namespace sylva::io {
namespace {

SplitPart parsePart(std::string_view text, std::string_view whole) {
  if (text == "all") return SplitPart::All;
  if (text == "train") return SplitPart::Train;
  if (text == "test") return SplitPart::Test;
  throw Error("split", "'" + std::string(whole) + "': expected all, train, test or subset=NAME before '@'");
}

const char* partName(SplitPart part) {
  switch (part) {
    case SplitPart::Train: return "train";
    case SplitPart::Test: return "test";
    case SplitPart::All: break;
  }
  return "all";
}

bool keepsPosition(std::size_t position, SplitPart part) {
  return part == SplitPart::All || (position % 2 == 0) == (part == SplitPart::Train);
}

}  // namespace

SplitSpec parseSplitSpec(std::string_view text) {
  SplitSpec spec;
  if (text.substr(0, 7) == "subset=") {
    spec.unit = SplitUnit::Subset;
    spec.subset = std::string(text.substr(7));
    if (spec.subset.empty()) throw Error("split", "'subset=' needs a subset name (e.g. subset=val)");
    return spec;
  }
  const std::size_t at = text.find('@');
  spec.part = parsePart(text.substr(0, at), text);
  if (at == std::string_view::npos) return spec;
  const std::string_view unit = text.substr(at + 1);
  if (unit == "item") {
    spec.unit = SplitUnit::Item;
  } else if (unit == "group" || unit == "seed") {
    spec.unit = SplitUnit::Group;
  } else if (unit.substr(0, 8) == "sectors=") {
    spec.unit = SplitUnit::Sector;
    const std::string_view n = unit.substr(8);
    const auto [end, ec] = std::from_chars(n.data(), n.data() + n.size(), spec.sectors);
    if (ec != std::errc() || end != n.data() + n.size() || spec.sectors < 2 || spec.sectors > 65536)
      throw Error("split", "'" + std::string(text) + "': sectors=N needs an integer N in 2..65536");
  } else {
    throw Error("split", "'" + std::string(text) + "': unknown unit '" + std::string(unit) +
                             "' (known: item, group, seed, sectors=N)");
  }
  return spec;
}

std::string toString(const SplitSpec& spec) {
  switch (spec.unit) {
    case SplitUnit::Subset: return "subset=" + spec.subset;
    case SplitUnit::Group: return std::string(partName(spec.part)) + "@group";
    case SplitUnit::Sector: return std::string(partName(spec.part)) + "@sectors=" + std::to_string(spec.sectors);
    case SplitUnit::Item: break;
  }
  return partName(spec.part);
}

std::vector<std::size_t> splitPositions(const std::vector<std::string>& groups,
                                        const std::vector<std::string>& subsets, const SplitSpec& spec) {
  const std::size_t n = groups.size();
  if (subsets.size() != n) throw Error("split", "groups and subsets differ in length");
  std::vector<std::size_t> out;
  switch (spec.unit) {
    case SplitUnit::Item:
      for (std::size_t i = 0; i < n; ++i)
        if (keepsPosition(i, spec.part)) out.push_back(i);
      break;
    case SplitUnit::Sector:
      for (std::size_t i = 0; i < n; ++i) out.push_back(i);
      break;
    case SplitUnit::Group: {
      // An item without a group is its own group, ranked after the named ones in item order
      // (the 0xFF lead byte sorts after any UTF-8 name, the padded position keeps item order).
      std::vector<std::string> key(n);
      std::set<std::string> names;
      for (std::size_t i = 0; i < n; ++i) {
        char own[24];
        std::snprintf(own, sizeof own, "\xff%016zu", i);
        key[i] = groups[i].empty() ? std::string(own) : groups[i];
        names.insert(key[i]);
      }
      std::map<std::string, std::size_t> rank;
      for (const std::string& g : names) rank.emplace(g, rank.size());
      for (std::size_t i = 0; i < n; ++i)
        if (keepsPosition(rank.at(key[i]), spec.part)) out.push_back(i);
      break;
    }
    case SplitUnit::Subset: {
      std::set<std::string> present;
      for (std::size_t i = 0; i < n; ++i) {
        if (subsets[i] == spec.subset) out.push_back(i);
        if (!subsets[i].empty()) present.insert(subsets[i]);
      }
      if (out.empty()) {
        std::string known;
        for (const std::string& s : present) known += (known.empty() ? "" : ", ") + s;
        throw Error("split", "no item is in subset '" + spec.subset + "' (" +
                                 (known.empty() ? std::string("this dataset has no subsets") : "subsets: " + known) + ")");
      }
      break;
    }
  }
  return out;
}

int azimuthSector(double azimuthRad, int sectors) noexcept {
  if (sectors <= 0 || !std::isfinite(azimuthRad)) return 0;
  double t = 0.5 - azimuthRad / (2.0 * std::numbers::pi);
  t -= std::floor(t);
  const int s = static_cast<int>(std::floor(t * sectors));
  return std::clamp(s, 0, sectors - 1);
}

int columnSector(int col, int cols, int sectors) noexcept {
  if (sectors <= 0 || cols <= 0) return 0;
  return static_cast<int>(static_cast<long long>(col) * sectors / cols);
}

bool sectorInSplit(int sector, SplitPart part) noexcept {
  return keepsPosition(static_cast<std::size_t>(sector), part);
}

std::vector<std::uint8_t> pointSplitMask(const PointCloud& cloud, const SplitSpec& spec) {
  std::vector<std::uint8_t> mask(cloud.size(), 1);
  if (spec.itemLevel()) return mask;
  const int n = spec.sectors;
  if (cloud.grid.organised()) {
    const int cols = cloud.grid.cols;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      mask[i] = sectorInSplit(columnSector(static_cast<int>(i % cols), cols, n), spec.part) ? 1 : 0;
  } else {
    for (std::size_t i = 0; i < cloud.size(); ++i)
      mask[i] = sectorInSplit(azimuthSector(std::atan2(cloud.y[i], cloud.x[i]), n), spec.part) ? 1 : 0;
  }
  return mask;
}

}  // namespace sylva::io
