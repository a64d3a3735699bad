// Split specs: grammar, canonical form, the item / group / subset rules and azimuth sectors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sylva/core/error.hpp"
#include "sylva/io/range_image.hpp"
#include "sylva/io/split.hpp"

namespace sylva::io {
namespace {

TEST(SplitSpec, ParsesEveryFormAndRoundTrips) {
  for (const char* text : {"all", "train", "test", "train@group", "test@group", "train@sectors=8", "test@sectors=2",
                           "subset=val"}) {
    const SplitSpec s = parseSplitSpec(text);
    EXPECT_EQ(toString(s), text);
  }
  EXPECT_EQ(toString(parseSplitSpec("train@item")), "train");
  EXPECT_EQ(toString(parseSplitSpec("test@seed")), "test@group");
  for (const char* bad : {"", "training", "train@", "train@sectors=1", "train@sectors=x", "train@sectors=8x",
                          "train@azimuth", "subset=", "Train"}) {
    EXPECT_THROW(parseSplitSpec(bad), Error) << bad;
  }
}

TEST(SplitSpec, ItemRuleAlternates) {
  const std::vector<std::string> none(5);
  EXPECT_EQ(splitPositions(none, none, parseSplitSpec("train")), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(splitPositions(none, none, parseSplitSpec("test")), (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(splitPositions(none, none, parseSplitSpec("all")).size(), 5u);
  EXPECT_EQ(splitPositions(none, none, parseSplitSpec("test@sectors=4")).size(), 5u);
}

TEST(SplitSpec, GroupRuleNeverSplitsAGroup) {
  const std::vector<std::string> groups = {"b", "a", "b", "c", "a", ""};
  const std::vector<std::string> none(groups.size());
  // Sorted groups: a (train), b (test), c (train); the ungrouped item is its own group after them.
  EXPECT_EQ(splitPositions(groups, none, parseSplitSpec("train@group")), (std::vector<std::size_t>{1, 3, 4}));
  EXPECT_EQ(splitPositions(groups, none, parseSplitSpec("test@group")), (std::vector<std::size_t>{0, 2, 5}));
}

TEST(SplitSpec, SubsetRuleAndItsError) {
  const std::vector<std::string> none(3), subsets = {"train", "val", "train"};
  EXPECT_EQ(splitPositions(none, subsets, parseSplitSpec("subset=train")), (std::vector<std::size_t>{0, 2}));
  try {
    splitPositions(none, subsets, parseSplitSpec("subset=test"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("subsets: train, val"), std::string::npos) << e.what();
  }
}

TEST(SplitSpec, AzimuthSectorMatchesTheRangeImageColumn) {
  // For every azimuth the sector of the point equals the sector of its range-image column when
  // the sector count divides the column count.
  for (int i = 0; i < 3600; ++i) {
    const double a = (i / 10.0 - 180.0) * std::numbers::pi / 180.0 + 1e-6;
    for (int sectors : {2, 8, 16}) {
      const int col = azimuthColumn(a, 2048);
      EXPECT_EQ(azimuthSector(a, sectors), columnSector(col, 2048, sectors)) << a << " " << sectors;
    }
  }
  // +x (forward) is the centre column, i.e. the first sector of the second half.
  EXPECT_EQ(azimuthSector(0.0, 2), 1);
  EXPECT_TRUE(sectorInSplit(0, SplitPart::Train));
  EXPECT_FALSE(sectorInSplit(1, SplitPart::Train));
  EXPECT_TRUE(sectorInSplit(1, SplitPart::All));
}

TEST(SplitSpec, PointMaskOfAnUnorganisedRing) {
  PointCloud ring;
  for (int i = 0; i < 360; ++i) {
    const double a = (i + 0.5) * std::numbers::pi / 180.0;
    ring.push(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0.f);
  }
  const auto train = pointSplitMask(ring, parseSplitSpec("train@sectors=4"));
  const auto test = pointSplitMask(ring, parseSplitSpec("test@sectors=4"));
  int n = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    EXPECT_NE(train[i], test[i]);
    n += train[i];
  }
  EXPECT_EQ(n, 180);
  const auto all = pointSplitMask(ring, parseSplitSpec("train"));
  EXPECT_EQ(std::count(all.begin(), all.end(), 1), 360);
}

}  // namespace
}  // namespace sylva::io
