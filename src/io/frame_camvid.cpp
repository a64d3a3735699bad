// camvid:DIR — CamVid (11-class SegNet form): DIR/{train,val,test}/NAME.png with per-pixel class
// ids in DIR/{train,val,test}annot/NAME.png. Contract: include/sylva/io/frame_dataset.hpp.
#include <system_error>

#include "frame_files.hpp"
#include "frame_kinds.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::io::detail {
namespace fs = std::filesystem;

namespace {

// Class names of the 11-class CamVid, id = position; 11 = Unlabelled (ignored in scoring).
constexpr const char* kCamvidClasses[] = {"sky",     "building",   "pole", "road",       "pavement",  "tree",
                                          "sign_symbol", "fence", "car",  "pedestrian", "bicyclist", "unlabelled"};

// Colours from DIR/camvid11.png (a 256 x 1 palette: entry i = colour of id i) when present, black
// otherwise: the palette is a listing file, not a sensor file.
std::shared_ptr<const Ontology> camvidOntology(const fs::path& root) {
  cv::Mat palette;
  if (fs::is_regular_file(root / "camvid11.png")) {
    palette = readImageFile(root / "camvid11.png");
    if (palette.rows != 1 || palette.cols < 12 || palette.depth() != CV_8U || palette.channels() < 3)
      throw Error((root / "camvid11.png").string(), "expected a 1-row 8-bit colour palette of at least 12 entries");
  }
  std::vector<OntologyClass> classes;
  for (int id = 0; id < 12; ++id) {
    cv::Vec3b bgr(0, 0, 0);
    if (!palette.empty()) {
      const uchar* p = palette.ptr<uchar>(0) + static_cast<std::size_t>(id) * palette.channels();
      bgr = cv::Vec3b(p[0], p[1], p[2]);  // OpenCV decodes to B, G, R(, A)
    }
    classes.push_back({id, kCamvidClasses[id], bgr});
  }
  return std::make_shared<const Ontology>(std::move(classes));
}

}  // namespace

FrameDataset openCamvidFrames(const std::string& rest) {
  FrameDataset ds;
  ds.root = rest;
  std::error_code ec;
  if (!fs::is_directory(ds.root, ec)) throw Error(rest, "dataset folder not found");
  bool anySubset = false;
  for (const std::string subset : {"train", "val", "test"}) {
    const auto images = filesByStem(ds.root / subset, ".png");
    if (images.empty()) continue;
    anySubset = true;
    const auto labels = filesByStem(ds.root / (subset + "annot"), ".png");
    for (const auto& [stem, path] : images) {
      FrameItem item;
      item.id = subset + "/" + stem;
      item.subset = subset;
      // Frames of one clip (0016E5_...) are seconds apart: a group split keeps clips whole.
      item.group = stem.substr(0, stem.find('_'));
      item.files["camera.rgb"] = path;
      item.sensors = Sensor::Camera;
      if (const auto label = labels.find(stem); label != labels.end()) {
        item.files["camera.class"] = label->second;
        item.sensors |= Sensor::Truth;
      }
      ds.items.push_back(std::move(item));
    }
  }
  if (!anySubset) throw Error(rest, "no train/, val/ or test/ folder with .png images");
  ds.pixelOntology = camvidOntology(ds.root);
  return ds;
}

void loadCamvidFrame(const FrameDataset& ds, const FrameItem& item, SensorSet wanted, Frame& frame) {
  if (!wanted.has(Sensor::Camera)) return;
  CameraImage cam = readCamera(item, "camera", "rgb", {"camera.rgb"});
  if (wanted.has(Sensor::Truth) && hasRole(item, "camera.class")) {
    PixelTruth t;
    t.classes = readPlane(*item.file("camera.class"), kDepth8U, cam.image.size());
    t.ontology = ds.pixelOntology;
    t.source = item.file("camera.class")->string();
    cam.truth = std::move(t);
  }
  frame.cameras.push_back(std::move(cam));
}

}  // namespace sylva::io::detail
