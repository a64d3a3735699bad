#include "terrain_support.hpp"

#include <nlohmann/json.hpp>

#include "fusion_support.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/io/label_grouping.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

LabelGrouping terrainGrouping(const io::FrameDataset& ds, const std::string& nameOrPath) {
  const LabelGrouping g = nameOrPath.empty() ? io::builtinGrouping(ds.kind + "-terrain") : io::resolveGrouping(nameOrPath);
  std::vector<std::string> names;
  for (const GroupClass& c : g.classes) names.push_back(c.name);
  if (names != terrain::terrainClassNames())
    throw Error(nameOrPath.empty() ? g.name : nameOrPath,
                "grouping classes " + nlohmann::json(names).dump() + " are not the terrain classes " +
                    nlohmann::json(terrain::terrainClassNames()).dump());
  return g;
}

Frame loadTerrainFrame(const io::FrameDataset& ds, const io::FrameItem& item, bool withScan, bool truth) {
  if (withScan && item.sensors.has(Sensor::Lidar)) return loadFusionFrame(ds, item, truth);
  SensorSet wanted = Sensor::Camera;
  if (truth) wanted |= Sensor::Truth;
  Frame f = io::loadFrame(ds, item, wanted);
  if (f.camera() == nullptr) throw Error(item.id, "item has no camera image (terrain classification needs one)");
  return f;
}

terrain::TerrainTruth terrainTruth(const Frame& frame, const LabelGrouping& g) {
  terrain::TerrainTruth t;
  const CameraImage* cam = frame.camera();
  if (cam != nullptr && cam->truth && !cam->truth->classes.empty()) {
    cv::Mat ids;
    cam->truth->classes.convertTo(ids, CV_32S);
    t.pixelClasses = cv::Mat(ids.size(), CV_8UC1, cv::Scalar(255));
    for (int y = 0; y < ids.rows; ++y) {
      const int* s = ids.ptr<int>(y);
      std::uint8_t* d = t.pixelClasses.ptr<std::uint8_t>(y);
      for (int x = 0; x < ids.cols; ++x) {
        const int c = s[x] < 0 ? -1 : g.classOf(static_cast<std::uint32_t>(s[x]));
        if (c >= 0) d[x] = static_cast<std::uint8_t>(c);
      }
    }
  }
  if (frame.scan() != nullptr && !frame.scan()->cloud.labels.empty()) {
    const std::vector<int> c = g.apply(frame.scan()->cloud.labels);
    t.pointClasses.assign(c.size(), -1);
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c[i] >= 0) t.pointClasses[i] = static_cast<std::int16_t>(c[i]);
  }
  return t;
}

terrain::TerrainClassifier readTerrainModel(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw Error(path.string(), "model file not found");
  return terrain::TerrainClassifier::fromDocument(io::readJsonFile(path), path.string());
}

cv::Mat terrainClassPicture(const cv::Mat& classes, const LabelGrouping& g) {
  cv::Mat out(classes.size(), CV_8UC3, cv::Scalar::all(0));
  for (int y = 0; y < classes.rows; ++y) {
    const std::uint8_t* c = classes.ptr<std::uint8_t>(y);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < classes.cols; ++x)
      if (c[x] < g.classes.size()) o[x] = g.classes[c[x]].colorBgr;
  }
  return out;
}

}  // namespace sylva::cli
