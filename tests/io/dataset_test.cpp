// Dataset specs and manifests: cwfid:/csv:/synthetic: on synthetic folders, manifest round trips,
// truth encodings and every manifest error (with file:line subjects).
#include "sylva/io/dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io_test_util.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::io {
namespace {
namespace fs = std::filesystem;
using sylva::test::expectError;
using sylva::test::merged;
using sylva::test::patternPlane;
using sylva::test::readText;
using sylva::test::samePlane;
using sylva::test::ScratchDir;
using sylva::test::writeImage;
using sylva::test::writeText;

const cv::Size kItemSize(19, 11);

bool samePath(const fs::path& a, const fs::path& b) {
  return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
}

TEST(TruthEncoding, NamesRoundTrip) {
  for (TruthEncoding e : {TruthEncoding::VegIs255, TruthEncoding::VegIs0, TruthEncoding::VegIsNonzero})
    EXPECT_EQ(parseTruthEncoding(truthEncodingName(e)), e);
  EXPECT_EQ(truthEncodingName(TruthEncoding::VegIs0), "veg=0");
  const Error err = expectError([] { parseTruthEncoding("veg=1"); });
  EXPECT_NE(err.problem().find("known: veg=255, veg=0, veg=nonzero"), std::string::npos);
}

// ---- cwfid: -------------------------------------------------------------------------------------

void makeCwfidFolder(const fs::path& root, const std::vector<std::string>& ids) {
  fs::create_directories(root / "images");
  fs::create_directories(root / "masks");
  const cv::Mat red = patternPlane(kItemSize, CV_8U, 1), nir = patternPlane(kItemSize, CV_8U, 2);
  for (const std::string& id : ids) {
    writeImage(root / "images" / (id + "_image.png"), merged({red, nir, red}));
    cv::Mat mask(kItemSize, CV_8UC1, cv::Scalar(255));
    mask(cv::Rect(0, 0, 5, 4)).setTo(0);  // 20 vegetation pixels
    writeImage(root / "masks" / (id + "_mask.png"), mask);
  }
}

TEST(Cwfid, ListsImagesSortedWithMasksAndLayout) {
  ScratchDir dir;
  makeCwfidFolder(dir.path(), {"012", "002", "005"});
  writeText(dir / "images" / "notes.txt", "ignored");
  writeText(dir / "images" / "002_annotation.png", "ignored: not an _image file");
  const Dataset ds = openDataset("cwfid:" + dir.path().string());
  EXPECT_EQ(ds.kind, "cwfid");
  EXPECT_EQ(ds.spec, "cwfid:" + dir.path().string());
  ASSERT_EQ(ds.items.size(), 3u);
  EXPECT_EQ(ds.items[0].id, "002");
  EXPECT_EQ(ds.items[1].id, "005");
  EXPECT_EQ(ds.items[2].id, "012");
  const DatasetItem& it = ds.items[0];
  EXPECT_EQ(it.layout, "cwfid");
  ASSERT_EQ(it.files.size(), 1u);
  EXPECT_TRUE(samePath(it.files[0], dir / "images" / "002_image.png"));
  EXPECT_TRUE(samePath(it.truth, dir / "masks" / "002_mask.png"));
  EXPECT_EQ(it.truthEncoding, TruthEncoding::VegIs0);

  const MultispectralImage img = loadItemImage(it);
  EXPECT_TRUE(samePlane(img.band(Band::Nir), patternPlane(kItemSize, CV_8U, 2)));
  const cv::Mat truth = loadItemTruth(it, img.size());
  EXPECT_EQ(truth.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(truth), 20);
  EXPECT_EQ(truth.at<uchar>(0, 0), 255);
  EXPECT_EQ(truth.at<uchar>(10, 18), 0);
}

TEST(Cwfid, EmptyImagesFolderIsAnError) {
  ScratchDir dir;
  fs::create_directories(dir / "images");
  const Error e = expectError([&] { openDataset("cwfid:" + dir.path().string()); });
  EXPECT_EQ(e.subject(), (dir / "images").string());
  EXPECT_NE(e.problem().find("no images found in " + (dir / "images").string()), std::string::npos)
      << e.what();
}

TEST(Cwfid, MissingFolders) {
  ScratchDir dir;
  const Error noImages = expectError([&] { openDataset("cwfid:" + dir.path().string()); });
  EXPECT_EQ(noImages.subject(), (dir / "images").string());
  EXPECT_EQ(noImages.problem(), "folder not found");
  const Error noRoot = expectError([&] { openDataset("cwfid:" + (dir / "nope").string()); });
  EXPECT_EQ(noRoot.subject(), (dir / "nope").string());
  EXPECT_THROW(openDataset("cwfid:"), Error);
}

TEST(Cwfid, NoMasksFolderMeansNoTruth) {
  ScratchDir dir;
  makeCwfidFolder(dir.path(), {"001"});
  fs::remove_all(dir / "masks");
  const Dataset ds = openDataset("cwfid:" + dir.path().string());
  ASSERT_EQ(ds.items.size(), 1u);
  EXPECT_TRUE(ds.items[0].truth.empty());
  const Error e = expectError([&] { loadItemTruth(ds.items[0], cv::Size()); });
  EXPECT_EQ(e.subject(), "001");
}

TEST(DatasetSpec, UnknownKind) {
  const Error e = expectError([] { openDataset("kitti:/data"); });
  EXPECT_EQ(e.subject(), "kitti:/data");
  EXPECT_NE(e.problem().find("cwfid:<dir>"), std::string::npos);
  EXPECT_THROW(openDataset("/some/folder"), Error);
}

// ---- manifests ---------------------------------------------------------------------------------

struct Scene {
  cv::Mat b, g, r, n;
};

Scene writeRgbNirScene(const fs::path& dir, const std::string& id) {
  Scene s{patternPlane(kItemSize, CV_8U, 3), patternPlane(kItemSize, CV_8U, 4), patternPlane(kItemSize, CV_8U, 5),
          patternPlane(kItemSize, CV_8U, 6)};
  fs::create_directories(dir);
  writeImage(dir / (id + "_rgb.png"), merged({s.b, s.g, s.r}));
  writeImage(dir / (id + "_nir.png"), s.n);
  cv::Mat truth(kItemSize, CV_8UC1, cv::Scalar(0));
  truth(cv::Rect(2, 3, 4, 5)).setTo(255);
  truth.at<uchar>(0, 0) = 7;  // neither 0 nor 255: the encodings must disagree about it
  writeImage(dir / (id + "_truth.png"), truth);
  return s;
}

TEST(Manifest, RoundTripWithRelativePaths) {
  ScratchDir dir;
  writeRgbNirScene(dir / "frames", "b2");
  writeRgbNirScene(dir / "frames", "a1");
  std::vector<DatasetItem> items(3);
  items[0] = {"b2", "rgb+nir", {dir / "frames/b2_rgb.png", dir / "frames/b2_nir.png"},
              dir / "frames/b2_truth.png", TruthEncoding::VegIs255, "shadow"};
  items[1] = {"a1", "rgb+nir", {dir / "frames/a1_rgb.png", dir / "frames/a1_nir.png"},
              dir / "frames/a1_truth.png", TruthEncoding::VegIsNonzero, "good"};
  // Awkward but legal: a comma, a quote, a leading '#' and spaces must survive quoting.
  items[2] = {"#c, \"3\"", "nir", {dir / "frames/a1_nir.png"}, {}, TruthEncoding::VegIs0, " over "};
  const fs::path manifest = dir / "out" / "manifest.csv";
  writeManifest(manifest, items);

  const std::string text = readText(manifest);
  EXPECT_EQ(text.rfind("id,layout,files,truth,truth_encoding,group\n", 0), 0u) << text;
  EXPECT_NE(text.find("../frames/b2_rgb.png;../frames/b2_nir.png"), std::string::npos) << text;
  EXPECT_EQ(text.find(dir.path().string()), std::string::npos) << "paths must be relative\n" << text;

  for (const std::string& spec : {"csv:" + manifest.string(), manifest.string()}) {
    const Dataset ds = openDataset(spec);
    EXPECT_EQ(ds.kind, "csv");
    EXPECT_TRUE(samePath(ds.root, dir / "out"));
    ASSERT_EQ(ds.items.size(), 3u);
    // Sorted by id: "#..." < "a1" < "b2".
    EXPECT_EQ(ds.items[0].id, items[2].id);
    EXPECT_EQ(ds.items[1].id, "a1");
    EXPECT_EQ(ds.items[2].id, "b2");
    const auto expectSame = [](const DatasetItem& got, const DatasetItem& want) {
      EXPECT_EQ(got.layout, want.layout);
      ASSERT_EQ(got.files.size(), want.files.size());
      for (size_t i = 0; i < got.files.size(); ++i) EXPECT_TRUE(samePath(got.files[i], want.files[i]));
      EXPECT_EQ(got.truth.empty(), want.truth.empty());
      if (!want.truth.empty()) {
        EXPECT_TRUE(samePath(got.truth, want.truth));
      }
      EXPECT_EQ(got.truthEncoding, want.truthEncoding);
      EXPECT_EQ(got.group, want.group);
    };
    expectSame(ds.items[0], items[2]);
    expectSame(ds.items[1], items[1]);
    expectSame(ds.items[2], items[0]);
  }
  // No temporary file left next to the manifest.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "out")) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(Manifest, LoadsImagesAndTruthPerEncoding) {
  ScratchDir dir;
  const Scene s = writeRgbNirScene(dir.path(), "s");
  std::vector<DatasetItem> items;
  for (auto [id, enc] : {std::pair{"e255", TruthEncoding::VegIs255}, std::pair{"e0", TruthEncoding::VegIs0},
                         std::pair{"enz", TruthEncoding::VegIsNonzero}})
    items.push_back({id, "rgb+nir", {dir / "s_rgb.png", dir / "s_nir.png"}, dir / "s_truth.png", enc, ""});
  writeManifest(dir / "m.csv", items);
  const Dataset ds = openDataset((dir / "m.csv").string());
  ASSERT_EQ(ds.items.size(), 3u);
  const MultispectralImage img = loadItemImage(ds.items[0]);
  EXPECT_TRUE(samePlane(img.band(Band::Red), s.r));
  EXPECT_TRUE(samePlane(img.band(Band::Nir), s.n));
  const int area = kItemSize.area();
  // Sorted ids: e0, e255, enz.
  EXPECT_EQ(cv::countNonZero(loadItemTruth(ds.items[0], img.size())), area - 20 - 1);
  EXPECT_EQ(cv::countNonZero(loadItemTruth(ds.items[1], img.size())), 20);
  EXPECT_EQ(cv::countNonZero(loadItemTruth(ds.items[2], img.size())), 21);
  const cv::Mat t = loadItemTruth(ds.items[2], cv::Size());
  double lo = 0, hi = 0;
  cv::minMaxLoc(t, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 255.0);

  const Error e = expectError([&] { loadItemTruth(ds.items[0], cv::Size(kItemSize.width, kItemSize.height + 1)); });
  EXPECT_EQ(e.subject(), (dir / "s_truth.png").string());
  EXPECT_NE(e.problem().find("mask size 19x11 differs from image size 19x12"), std::string::npos);
}

TEST(Manifest, SixteenBitTruthFullScaleIsVegetation) {
  ScratchDir dir;
  cv::Mat truth(kItemSize, CV_16UC1, cv::Scalar(0));
  truth(cv::Rect(0, 0, 3, 3)).setTo(65535);
  truth.at<ushort>(5, 5) = 255;  // not full scale for 16-bit
  writeImage(dir / "t.png", truth);
  DatasetItem item{"x", "nir", {dir / "n.png"}, dir / "t.png", TruthEncoding::VegIs255, ""};
  EXPECT_EQ(cv::countNonZero(loadItemTruth(item, kItemSize)), 9);
  item.truthEncoding = TruthEncoding::VegIsNonzero;
  EXPECT_EQ(cv::countNonZero(loadItemTruth(item, kItemSize)), 10);
}

TEST(Manifest, CommentsBlankLinesCrlfBomQuotesAndColumnOrder) {
  ScratchDir dir;
  writeRgbNirScene(dir.path(), "q");
  writeText(dir / "m.csv",
            "\xEF\xBB\xBF# a comment\r\n"
            "\r\n"
            "group, files ,id,layout,extra\r\n"
            "  # indented comment\r\n"
            "good,\"q_rgb.png; q_nir.png\",\"q,1\",rgb+nir,whatever\r\n"
            "\"sh\"\"ade\",q_nir.png,q2,nir,\n");
  const Dataset ds = openDataset("csv:" + (dir / "m.csv").string());
  ASSERT_EQ(ds.items.size(), 2u);
  EXPECT_EQ(ds.items[0].id, "q,1");
  EXPECT_EQ(ds.items[0].group, "good");
  ASSERT_EQ(ds.items[0].files.size(), 2u);
  EXPECT_TRUE(samePath(ds.items[0].files[1], dir / "q_nir.png"));
  EXPECT_TRUE(ds.items[0].truth.empty());
  EXPECT_EQ(ds.items[0].truthEncoding, TruthEncoding::VegIs255);
  EXPECT_EQ(ds.items[1].group, "sh\"ade");
  EXPECT_NO_THROW(loadItemImage(ds.items[0]));
}

TEST(Manifest, SyntheticSpecReadsManifestCsv) {
  ScratchDir dir;
  writeRgbNirScene(dir / "scene", "s");
  writeManifest(dir / "scene" / "manifest.csv",
                {{"s", "rgb+nir", {dir / "scene/s_rgb.png", dir / "scene/s_nir.png"}, {},
                  TruthEncoding::VegIs255, "good"}});
  const Dataset ds = openDataset("synthetic:" + (dir / "scene").string());
  EXPECT_EQ(ds.kind, "synthetic");
  ASSERT_EQ(ds.items.size(), 1u);
  EXPECT_EQ(ds.items[0].group, "good");
  const Error e = expectError([&] { openDataset("synthetic:" + (dir / "missing").string()); });
  EXPECT_EQ(e.subject(), (dir / "missing").string());
}

TEST(Manifest, MissingBandFileReportedAtLoadNotAtOpen) {
  ScratchDir dir;
  writeText(dir / "m.csv", "id,layout,files\nx,rgb+nir,x_rgb.png;x_nir.png\n");
  const Dataset ds = openDataset((dir / "m.csv").string());
  ASSERT_EQ(ds.items.size(), 1u);
  const Error e = expectError([&] { loadItemImage(ds.items[0]); });
  EXPECT_EQ(e.subject(), (dir / "x_rgb.png").string());
}

// Each malformed manifest must fail with subject "<file>:<line>" and a specific problem.
struct BadManifest {
  const char* name;
  const char* text;
  int line;  // 0 = subject is the file without a line
  const char* problem;
};

class ManifestErrors : public ::testing::TestWithParam<BadManifest> {};

TEST_P(ManifestErrors, NameFileLineAndProblem) {
  const BadManifest& bad = GetParam();
  ScratchDir dir;
  const fs::path p = dir / "m.csv";
  writeText(p, bad.text);
  const Error e = expectError([&] { openDataset("csv:" + p.string()); });
  const std::string subject = bad.line ? p.string() + ":" + std::to_string(bad.line) : p.string();
  EXPECT_EQ(e.subject(), subject) << e.what();
  EXPECT_NE(e.problem().find(bad.problem), std::string::npos) << e.what();
}

INSTANTIATE_TEST_SUITE_P(
    All, ManifestErrors,
    ::testing::Values(
        BadManifest{"MissingColumn", "id,files\na,x.png\n", 1, "required column 'layout'"},
        BadManifest{"DuplicateColumn", "id,layout,files,id\n", 1, "duplicate column 'id'"},
        BadManifest{"UnknownLayout", "id,layout,files\n\na,rgbx,x.png\n", 3,
                    "unknown layout 'rgbx' (known: cwfid, rgbn, rgb+nir, rgb, red+nir, nir"},
        BadManifest{"WrongFileCount", "id,layout,files\na,rgb+nir,x.png\n", 2,
                    "layout 'rgb+nir' needs 2 file(s) (rgb;nir), found 1"},
        BadManifest{"EmptyFileName", "id,layout,files\na,rgb+nir,x.png;\n", 2, "empty file name"},
        BadManifest{"DuplicateId", "id,layout,files\na,nir,x.png\n# c\na,nir,y.png\n", 4,
                    "duplicate id 'a' (first on line 2)"},
        BadManifest{"UnknownEncoding", "id,layout,files,truth,truth_encoding\na,nir,x.png,t.png,veg=1\n",
                    2, "unknown truth encoding 'veg=1'"},
        BadManifest{"TooFewFields", "id,layout,files,group\na,nir,x.png\n", 2,
                    "expected 4 fields as in the header, found 3"},
        BadManifest{"TooManyFields", "id,layout,files\na,nir,x.png,extra\n", 2, "found 4"},
        BadManifest{"UnterminatedQuote", "id,layout,files\n\"a,nir,x.png\n", 2, "unterminated quoted"},
        BadManifest{"TextAfterQuote", "id,layout,files\n\"a\"b,nir,x.png\n", 2, "after a quoted field"},
        BadManifest{"StrayQuote", "id,layout,files\na\"b,nir,x.png\n", 2, "quote inside"},
        BadManifest{"EmptyId", "id,layout,files\n,nir,x.png\n", 2, "empty id"},
        BadManifest{"PathInId", "id,layout,files\n../a,nir,x.png\n", 2, "path separator"},
        BadManifest{"NoHeader", "# only a comment\n\n", 0, "no header row"},
        BadManifest{"NoItems", "id,layout,files\n", 0, "no items"}),
    [](const ::testing::TestParamInfo<BadManifest>& info) { return std::string(info.param.name); });

TEST(Manifest, MissingManifestFile) {
  ScratchDir dir;
  const Error e = expectError([&] { openDataset("csv:" + (dir / "none.csv").string()); });
  EXPECT_EQ(e.subject(), (dir / "none.csv").string());
  EXPECT_EQ(e.problem(), "manifest not found");
}

TEST(Manifest, WriteRejectsUnrepresentableItems) {
  ScratchDir dir;
  EXPECT_THROW(writeManifest(dir / "m.csv", {{"a", "rgb+nir", {dir / "x.png"}, {}, {}, ""}}), Error);
  EXPECT_THROW(writeManifest(dir / "m.csv", {{"a", "nir", {dir / "x;y.png"}, {}, {}, ""}}), Error);
  EXPECT_THROW(writeManifest(dir / "m.csv", {{"a/b", "nir", {dir / "x.png"}, {}, {}, ""}}), Error);
  EXPECT_THROW(writeManifest(dir / "m.csv", {{"a", "nir", {dir / "x.png"}, {}, {}, "two\nlines"}}),
               Error);
  EXPECT_THROW(writeManifest(dir / "m.csv", {{"a", "nir", {dir / "x.png"}, {}, {}, ""},
                                              {"a", "nir", {dir / "y.png"}, {}, {}, ""}}),
               Error);
  EXPECT_FALSE(fs::exists(dir / "m.csv"));
}

}  // namespace
}  // namespace sylva::io
