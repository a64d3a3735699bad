// Contract: multicam_support.hpp.
#include "multicam_support.hpp"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/calibration_file.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

fs::path groundReferencePath(const io::FrameItem& item, const std::string& referenceOverride) {
  if (!referenceOverride.empty()) return referenceOverride;
  const fs::path* calib = item.file("calib.multicam");
  const fs::path dir = calib != nullptr ? calib->parent_path()
                                        : (item.file("pmd.a1") != nullptr ? item.file("pmd.a1")->parent_path() : fs::path());
  return dir / "multicam_ground_reference.tiff";
}

calibration::FlatGroundReference readGroundReference(const fs::path& tiff) {
  if (!fs::is_regular_file(tiff))
    throw Error(tiff.string(), "missing flat-ground reference (record one with `sylva synth scene --ground-reference "
                               "N`, or use --set extraction.geometry=intrinsics)");
  fs::path yaml = tiff;
  yaml.replace_extension(".yaml");
  if (!fs::is_regular_file(yaml)) throw Error(yaml.string(), "missing: the mount of the flat-ground reference");
  const CalibrationTable t = io::readCalibrationFile(yaml);
  const auto* h = t.find("height_m");
  const auto* p = t.find("pitch_deg");
  if (h == nullptr || p == nullptr || h->empty() || p->empty())
    throw Error(yaml.string(), "needs height_m and pitch_deg (the mount the reference was recorded at)");
  calibration::FlatGroundReference ref;
  ref.range = io::readImageFile(tiff);
  if (ref.range.type() != CV_32FC1) throw Error(tiff.string(), "expected a float32 single-channel range image");
  ref.mount = {h->front(), p->front()};
  ref.source = tiff.string();
  return ref;
}

vegetation::MultiCamView loadMultiCamView(const io::FrameDataset& dataset, const io::FrameItem& item,
                                          const std::string& referenceOverride, bool withReference) {
  const Frame frame =
      io::loadFrame(dataset, item, Sensor::Camera | Sensor::Pmd | Sensor::Truth | Sensor::Calibration);
  vegetation::MultiCamView view = vegetation::multiCamView(frame);
  if (withReference) view.reference = readGroundReference(groundReferencePath(item, referenceOverride));
  return view;
}

std::vector<io::FrameItem> multiCamItems(const io::FrameDataset& dataset) {
  std::vector<io::FrameItem> out;
  for (const io::FrameItem& item : dataset.items)
    if (item.file("multicam.rgb") != nullptr && item.file("pmd.a1") != nullptr) out.push_back(item);
  if (out.empty())
    throw Error(dataset.spec, "no MultiCam frames (render them with `sylva synth scene --sensors multicam`)");
  return out;
}

void writeMultiCamModel(const fs::path& path, const vegetation::MultiCamClassifier& model) {
  io::writeJsonAtomic(path, model.toJson());
}

vegetation::MultiCamClassifier readMultiCamModel(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw Error(path.string(), "model file not found (sylva train multicam --out FILE)");
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::exception&) {
    throw Error(path.string(), "not valid JSON: not a MultiCam model (sylva train multicam writes one)");
  }
  return vegetation::MultiCamClassifier::fromJson(j, path.string());
}

MultiCamTruth multiCamTruth(const io::FrameDataset& dataset, const io::FrameItem& item) {
  const Frame frame = io::loadFrame(dataset, item, Sensor::Camera | Sensor::Truth);
  const CameraImage* cam = frame.camera("multicam");
  if (cam == nullptr) throw Error(item.id, "no MultiCam colour image");
  MultiCamTruth t;
  if (cam->truth) {
    t.vegetation = vegetation::vegetationTruthOf(*cam->truth);
    t.classes = cam->truth->classes;
    t.ontology = cam->truth->ontology;
  }
  if (t.vegetation.empty()) throw Error(item.id, "no MultiCam vegetation truth (multicam_NNNN_class.png)");
  return t;
}

}  // namespace sylva::cli
