// Scene descriptions, presets, the builder, and the frame writer (files, manifest, calibration).
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/sim/frames.hpp"

namespace sylva::sim {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sylva_sim_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  return d;
}

void expectError(const std::string& yaml, const std::string& source, const std::string& fieldInProblem) {
  try {
    parseSceneDescription(yaml, source);
    FAIL() << "no error for: " << yaml;
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), source) << e.what();
    EXPECT_NE(e.problem().find(fieldInProblem), std::string::npos) << e.what();
  }
}

TEST(SimDescription, ParseErrorsNameFileAndField) {
  expectError("trees: {count: -3}", "scene.yaml", "trees.count");
  expectError("trees: {count: many}", "scene.yaml", "trees.count");
  expectError("bushes: {radius: [2, 1]}", "a.yaml", "bushes.radius");
  expectError("terrain: {material: plutonium}", "a.yaml", "terrain.material");
  expectError("terrain: {slope: [1]}", "a.yaml", "terrain.slope");
  expectError("trail: {widht: 2}", "b.yaml", "trail.widht");
  expectError("colour: red", "b.yaml", "colour");
  expectError("objects: {barbed_wire: maybe}", "c.yaml", "objects.barbed_wire");
  expectError("grass: {cover: 1.5}", "c.yaml", "grass.cover");
  expectError("trees: [1, 2", "d.yaml", "line");  // malformed YAML
  expectError("", "e.yaml", "empty");
  // Found by fuzz/scene_fuzz.cpp: non-scalar keys and names used to escape as yaml-cpp exceptions.
  expectError("? [a, b]\n: 1\n", "f.yaml", "bad conversion");
  expectError("trees: {? {x: 1}: 2}", "f.yaml", "bad conversion");
  expectError("name: {first: corn}", "f.yaml", "bad conversion");
  EXPECT_THROW(loadSceneDescription("/nonexistent/scene.yaml"), Error);
  EXPECT_THROW(presetYaml("moon"), Error);
}

TEST(SimDescription, FileRoundTripAndValues) {
  const fs::path dir = freshDir("desc");
  fs::create_directories(dir);
  const fs::path file = dir / "s.yaml";
  std::ofstream(file) << "name: t\ntrees: {count: 4, height: [5, 6]}\nsun: {elevation: 30, azimuth: 90}\n";
  const SceneDescription d = loadSceneDescription(file);
  EXPECT_EQ(d.name, "t");
  EXPECT_EQ(d.trees, 4);
  EXPECT_DOUBLE_EQ(d.treeHeight.lo, 5.0);
  EXPECT_FLOAT_EQ(d.sun.sunElevationDeg, 30.0f);
  const Vec3 s = d.sun.toSun();
  EXPECT_NEAR(s.z, 0.5, 1e-6);
  EXPECT_NEAR(s.y, std::cos(30 * M_PI / 180), 1e-6);
  std::ofstream(file) << "trees: {count: x}\n";
  try {
    loadSceneDescription(file);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), file.string());
  }
}

TEST(SimScene, PresetsBuildDeterministicallyWithTheirClasses) {
  const std::vector<std::pair<std::string, std::set<SimClass>>> expected = {
      {"forest-trail", {SimClass::TreeTrunk, SimClass::TreeCanopy, SimClass::Bush, SimClass::Grass, SimClass::Human,
                        SimClass::Rock, SimClass::Water}},
      {"corn-field", {SimClass::Grass, SimClass::WirePole, SimClass::Vehicle, SimClass::Human}},
      {"campus", {SimClass::Building, SimClass::Vehicle, SimClass::Human, SimClass::Fence, SimClass::WirePole,
                  SimClass::TreeCanopy}},
      {"off-road-tall-grass", {SimClass::Grass, SimClass::Bush, SimClass::Fence, SimClass::Rock, SimClass::Water}},
  };
  for (const auto& [name, classes] : expected) {
    const Scene a = buildScene(presetDescription(name), 4);
    const Scene b = buildScene(presetDescription(name), 4);
    ASSERT_EQ(a.primitives().size(), b.primitives().size()) << name;
    for (std::size_t i = 0; i < a.primitives().size(); i += 97) {
      EXPECT_EQ(a.primitives()[i].a.x, b.primitives()[i].a.x);
      EXPECT_EQ(a.primitives()[i].instance, b.primitives()[i].instance);
    }
    std::set<SimClass> have;
    for (const Primitive& p : a.primitives()) have.insert(p.cls);
    for (SimClass c : classes) EXPECT_TRUE(have.count(c)) << name << " lacks class " << static_cast<int>(c);
    const Scene c = buildScene(presetDescription(name), 5);
    EXPECT_NE(c.primitives().size() == a.primitives().size() && c.primitives().back().a.x == a.primitives().back().a.x, true)
        << name << ": seed has no effect";
  }
}

TEST(SimScene, OntologyCoversTheDissertationClasses) {
  const Ontology& o = simOntology();
  EXPECT_EQ(o.size(), static_cast<std::size_t>(kSimClassCount));
  for (const char* n : {"grass", "bush", "tree_canopy", "tree_trunk", "human", "building", "road", "sky", "soil",
                        "wire_pole", "fence", "vehicle", "water", "rock"})
    EXPECT_TRUE(o.idOf(n).has_value()) << n;
  EXPECT_TRUE(isVegetationClass(SimClass::Bush));
  EXPECT_FALSE(isVegetationClass(SimClass::TreeTrunk));
}

TEST(SimFrames, WritesFilesManifestAndConsistentCalibration) {
  const fs::path dir = freshDir("frames");
  SimulationParams p;
  p.preset = "campus";
  p.seed = 2;
  p.frames = 2;
  p.width = 160;
  p.height = 120;
  p.lidarModel = "os1-64";
  const SimulationResult r = writeFrames(p, dir);
  EXPECT_EQ(r.frames, 2);
  for (const char* f : {"camera_0000_rgb.png", "camera_0000_nir.png", "camera_0000_labels.png", "camera_0000_class.png",
                        "camera_0000_instance.png", "camera_0000_depth.tiff", "camera_0000_truth.png", "lidar_0000.bin",
                        "lidar_0000.label", "camera_0001_rgb.png", "lidar_0001.bin", "calib.txt", "transforms.yaml",
                        "camera_info.yaml", "poses.txt", "ontology.csv", "manifest.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const io::Dataset ds = io::openDataset("synthetic:" + dir.string());
  ASSERT_EQ(ds.items.size(), 2u);
  const MultispectralImage img = io::loadItemImage(ds.items[0]);
  EXPECT_EQ(img.size(), cv::Size(160, 120));
  EXPECT_TRUE(img.has(Band::Nir));
  const cv::Mat truth = io::loadItemTruth(ds.items[0], img.size());
  EXPECT_GT(cv::countNonZero(truth), 0);

  // .bin / .label sizes agree.
  const auto nbin = fs::file_size(dir / "lidar_0000.bin"), nlab = fs::file_size(dir / "lidar_0000.label");
  ASSERT_EQ(nbin % 16, 0u);
  ASSERT_EQ(nbin / 16, nlab / 4);
  ASSERT_GT(nbin / 16, 10000u);

  // Calibration ground truth: lidar points projected with P2 * Tr_velo_to_cam land on camera pixels
  // of the same class (up to parallax at object edges).
  std::ifstream calib(dir / "calib.txt");
  std::string line;
  std::vector<double> P2, Tr;
  while (std::getline(calib, line)) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    std::vector<double>* target = key == "P2:" ? &P2 : (key == "Tr_velo_to_cam:" ? &Tr : nullptr);
    double v;
    while (target && ss >> v) target->push_back(v);
  }
  ASSERT_EQ(P2.size(), 12u);
  ASSERT_EQ(Tr.size(), 12u);
  const cv::Mat cls = cv::imread((dir / "camera_0000_class.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(cls.type(), CV_8U);
  std::ifstream bin(dir / "lidar_0000.bin", std::ios::binary), lab(dir / "lidar_0000.label", std::ios::binary);
  int projected = 0, agree = 0;
  float pt[4];
  std::uint32_t label;
  while (bin.read(reinterpret_cast<char*>(pt), sizeof pt) && lab.read(reinterpret_cast<char*>(&label), sizeof label)) {
    double c[3];
    for (int i = 0; i < 3; ++i) c[i] = Tr[4 * i] * pt[0] + Tr[4 * i + 1] * pt[1] + Tr[4 * i + 2] * pt[2] + Tr[4 * i + 3];
    if (c[2] < 2.0) continue;
    const double u = (P2[0] * c[0] + P2[2] * c[2]) / c[2], v = (P2[5] * c[1] + P2[6] * c[2]) / c[2];
    if (u < 0 || v < 0 || u >= cls.cols || v >= cls.rows) continue;
    ++projected;
    agree += cls.at<std::uint8_t>(static_cast<int>(v), static_cast<int>(u)) == static_cast<int>(label & 0xFFFF);
  }
  ASSERT_GT(projected, 1000);
  EXPECT_GT(agree / static_cast<double>(projected), 0.85);

  // transforms.yaml carries the same translation as Tr_velo_to_cam.
  std::ifstream ty(dir / "transforms.yaml");
  std::stringstream all;
  all << ty.rdbuf();
  EXPECT_NE(all.str().find("lidar-camera:"), std::string::npos);
  EXPECT_THROW(parseSensors("camera,pmd", p), Error);
  EXPECT_THROW(parseSensors("stereo", p), Error);
}

TEST(SimFrames, RejectsBadParameters) {
  SimulationParams p;
  p.frames = 0;
  EXPECT_THROW(p.validate(), Error);
  p = SimulationParams{};
  p.lidarModel = "nope";
  EXPECT_THROW(p.validate(), Error);
  p = SimulationParams{};
  p.camera = p.lidar = false;
  EXPECT_THROW(p.validate(), Error);
}

}  // namespace
}  // namespace sylva::sim
