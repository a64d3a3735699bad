// sylva dataset info: listing, split sizes, --check, and the error paths (bad spec, bad split,
// a damaged item reported on one line with exit code 2 while the others are still checked).
#include "cli_support.hpp"
#include "test_data.hpp"

namespace sylva::test {
namespace {

class DatasetCli : public CliTest {};

TEST_F(DatasetCli, ListsItemsSensorsAndSplitSizes) {
  SYLVA_REQUIRE_DATA("semantickitti-mini");
  const std::string ds = "semantickitti:" + dataPath("semantickitti-mini").string();
  const CliResult r = run({"dataset", "info", "--dataset", ds, "--split", "test@group"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("12 items, 6 groups"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("by item train 6 / test 6; by group train 6 / test 6"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("split test@group: 6 items"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("01/000009  01     camera,lidar,stereo,truth,calibration"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("00/000000"), std::string::npos) << "sequence 00 is in the train part";
}

TEST_F(DatasetCli, CheckLoadsEveryItemAndReportsABadOneOnOneLine) {
  SYLVA_REQUIRE_DATA("kitti-object-samples");
  std::filesystem::copy(dataPath("kitti-object-samples"), dir() / "k", std::filesystem::copy_options::recursive);
  std::filesystem::resize_file(dir() / "k/velodyne/000001.bin", 10);
  const CliResult r = run({"dataset", "info", "--dataset", "kitti:" + path("k"), "--check"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("sylva: error: " + path("k/velodyne/000001.bin")), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("000000  "), std::string::npos);
  EXPECT_NE(r.out.find("points (kitti-laser-order)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("000002  "), std::string::npos) << "items after the bad one are still checked";
}

TEST_F(DatasetCli, HelpListsTheKindsAndExamples) {
  const CliResult r = run({"dataset", "info", "--help"});
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* text : {"Examples:", "sim:", "semantickitti:", "camvid:", "@sectors=N"})
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
}

TEST_F(DatasetCli, BadSpecAndBadSplitFailWithOneLine) {
  CliResult r = run({"dataset", "info", "--dataset", "nosuch:" + path("x")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("sylva: error: nosuch:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown frame dataset kind"), std::string::npos) << r.err;
  r = run({"dataset", "info", "--dataset", "kitti:" + path("missing")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dataset folder not found"), std::string::npos) << r.err;
  r = run({"dataset", "info", "--dataset", "kitti:" + path("."), "--split", "train@azimuth"});
  EXPECT_EQ(r.code, 64);  // a bad option value is a usage error (docs/cli.md "Exit codes")
  EXPECT_NE(r.err.find("sylva: error: --split: "), std::string::npos) << r.err;
  EXPECT_EQ(r.errorLines().size(), 1u) << r.err;
}

}  // namespace
}  // namespace sylva::test
