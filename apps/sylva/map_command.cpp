// sylva map — the planner's 2.5D grid map of one (classified) lidar cloud (issue 20, part 3).
//
//   sylva map --cloud SCAN [--labels L [--grouping G | --classes a,b,c]] [--vegetation-classes a,b]
//             [--resolution 0.2] [--length 40] [--length-y L] [--centre X,Y] [--frame-id F]
//             [--set map.KEY=VALUE ...] --out OUT
//
// --labels: a .label file (uint32 per point). Its values are read as class indices of
// `sylva classify cloud` (the class names from --classes, or else from the report.json of the
// classify run in the label file's folder), or with --grouping as dataset ids (lower 16 bits, as
// SemanticKITTI / RELLIS store them) mapped through a label grouping (built-in name or YAML).
// Writes OUT/<layer>.tiff (float32, NaN = no data) and OUT/<layer>.png for every layer of
// mapping/terrain_map.hpp, OUT/occupancy.json (a nav_msgs/OccupancyGrid as JSON) and
// OUT/occupancy.png, and OUT/report.json. --bag FILE (built with ROS 1) also writes the map as one
// grid_map_msgs/GridMap message on --topic into a new bag FILE. Bad input prints one "sylva: error: <file>: ..." line and
// writes nothing.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "render.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/io/label_grouping.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva/mapping/occupancy_grid.hpp"
#include "sylva/mapping/terrain_map.hpp"
#include "sylva/terrain/cloud_model.hpp"
#ifdef SYLVA_HAVE_ROS1
#include "sylva_ros/bag_file.hpp"
#include "sylva_ros/grid_map_message.hpp"
#endif

namespace sylva::cli {

namespace {

namespace fs = std::filesystem;

struct MapOptions {
  std::string cloud, labels, grouping, classes, vegetationClasses;
  double resolution = 0.2, length = 40.0, lengthY = 0.0;
  std::string centre, frameId = "base_link";
  std::vector<std::string> sets;
  std::string out;
  std::string bag, topic = "/sylva/grid_map";
  double stamp = 0.0;
  RerunOptions rerun;
};

struct MapSettings {
  mapping::GridGeometry geometry;
  mapping::TerrainMapParams terrain;
  mapping::OccupancyParams occupancy;
};

std::vector<std::string> mapSplitList(const std::string& list) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : list + ",") {
    if (c != ',') {
      cur += c;
      continue;
    }
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  }
  return out;
}

MapSettings mapSettings(const MapOptions& o) {
  MapSettings s;
  s.geometry.resolution = o.resolution;
  s.geometry.lengthX = o.length;
  s.geometry.lengthY = o.lengthY > 0 ? o.lengthY : o.length;
  s.geometry.frameId = o.frameId;
  if (!o.centre.empty()) {
    const std::vector<std::string> xy = mapSplitList(o.centre);
    if (xy.size() != 2) throw Error("--centre", "expected X,Y in metres, got '" + o.centre + "'");
    s.geometry.centreX = parseNumber(xy[0], "--centre");
    s.geometry.centreY = parseNumber(xy[1], "--centre");
  }
  // --set map.KEY=VALUE: the key names its table (geometry, ground clustering or occupancy).
  for (const std::string& entry : o.sets) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--set", "expected map.KEY=VALUE, got '" + entry + "'");
    std::string key = entry.substr(0, eq);
    if (key.rfind("map.", 0) == 0) key = key.substr(4);
    const std::string value = entry.substr(eq + 1);
    const auto has = [&key](const auto& table) {
      const auto keys = table.keys();
      return std::find(keys.begin(), keys.end(), key) != keys.end();
    };
    try {
      if (has(mapping::GridGeometry::table()))
        mapping::GridGeometry::table().set(s.geometry, key, value, "map");
      else if (has(mapping::TerrainMapParams::table()))
        mapping::TerrainMapParams::table().set(s.terrain, key, value, "map");
      else if (has(mapping::OccupancyParams::table()))
        mapping::OccupancyParams::table().set(s.occupancy, key, value, "map");
      else
        throw Error("map." + key, "unknown parameter (sylva map --help lists them)");
    } catch (const Error& e) {
      throw Error("--set", e.subject() + ": " + e.problem());
    }
  }
  const auto flagOf = [](const std::string& path) -> std::string {
    if (path == "map.resolution") return "--resolution";
    if (path == "map.lengthX" || path == "map.lengthY") return "--length";
    if (path == "map.frameId") return "--frame-id";
    return "--set";
  };
  try {
    s.geometry.validate();
    s.terrain.validate();
    s.occupancy.validate();
  } catch (const Error& e) {
    throw Error(flagOf(e.subject()), e.subject() + ": " + e.problem());
  }
  return s;
}

// The classes of the label file: --grouping (dataset ids), --classes, or the classify report
// beside the labels.
mapping::PointClasses readPointClasses(const MapOptions& o, std::size_t points) {
  mapping::PointClasses pc;
  const std::vector<std::uint32_t> raw = io::readLabelFile(o.labels, static_cast<long long>(points));
  if (!o.grouping.empty()) {
    const LabelGrouping g = io::resolveGrouping(o.grouping);
    for (const GroupClass& c : g.classes) pc.classNames.push_back(c.name);
    pc.classOfPoint.reserve(raw.size());
    for (std::uint32_t v : raw) pc.classOfPoint.push_back(std::max(-1, g.classOf(io::semanticId(v))));
  } else {
    if (!o.classes.empty()) {
      pc.classNames = mapSplitList(o.classes);
    } else {
      const fs::path report = fs::path(o.labels).parent_path() / "report.json";
      if (!fs::exists(report))
        throw Error(o.labels, "give --classes or --grouping: no report.json of `sylva classify cloud` beside it");
      const nlohmann::json j = io::readJsonFile(report);
      if (j.value("command", "") != "classify cloud" || !j.contains("classes") || !j["classes"].is_array())
        throw Error(report.string(), "not a `sylva classify cloud` report with \"classes\": give --classes or --grouping");
      for (const auto& c : j["classes"]) pc.classNames.push_back(c.get<std::string>());
    }
    if (pc.classNames.empty()) throw Error("--classes", "no class names");
    pc.classOfPoint.reserve(raw.size());
    for (std::uint32_t v : raw) {
      if (v == terrain::kUnclassifiedLabel) {
        pc.classOfPoint.push_back(-1);
        continue;
      }
      if (v >= pc.classNames.size())
        throw Error(o.labels, "label " + std::to_string(v) + " but only " + std::to_string(pc.classNames.size()) +
                                  " classes (" + o.classes + "); a dataset's own ids need --grouping");
      pc.classOfPoint.push_back(static_cast<int>(v));
    }
  }
  if (o.vegetationClasses.empty()) {
    pc.vegetationClass = mapping::vegetationByName(pc.classNames);
  } else {
    pc.vegetationClass.assign(pc.classNames.size(), false);
    for (const std::string& name : mapSplitList(o.vegetationClasses)) {
      const auto it = std::find(pc.classNames.begin(), pc.classNames.end(), name);
      if (it == pc.classNames.end()) throw Error("--vegetation-classes", "no class '" + name + "' among the labels' classes");
      pc.vegetationClass[static_cast<std::size_t>(it - pc.classNames.begin())] = true;
    }
  }
  return pc;
}

// A cell picture big enough to read: nearest-neighbour upscaling to about 600 pixels.
cv::Mat mapCellsEnlarged(const cv::Mat& cells) {
  const int factor = std::max(1, 600 / std::max(cells.rows, cells.cols));
  cv::Mat out;
  cv::resize(cells, out, cv::Size(), factor, factor, cv::INTER_NEAREST);
  return out;
}

cv::Vec3b mapClassColour(std::size_t k, const std::string& name) {
  const std::string n = toLowerAscii(name);
  if (n == "scatter" || n == "vegetation") return {0, 200, 0};
  if (n == "linear") return {0, 0, 255};
  if (n == "surface") return {200, 120, 60};
  static const cv::Vec3b palette[] = {{0, 200, 255}, {255, 0, 200}, {128, 128, 0}, {0, 128, 255},
                                      {255, 255, 0}, {128, 0, 128}, {0, 255, 128}, {64, 64, 200}};
  return palette[k % (sizeof palette / sizeof palette[0])];
}

cv::Mat mapLayerPicture(const mapping::GridMap& map, const std::string& name, const mapping::PointClasses& pc) {
  const cv::Mat values = map.toImage(name);
  if (name == "structure") {
    std::vector<cv::Vec3b> colours;
    for (std::size_t k = 0; k < pc.classNames.size(); ++k) colours.push_back(mapClassColour(k, pc.classNames[k]));
    cv::Mat pic(values.size(), CV_8UC3, cv::Scalar(0, 0, 0));
    for (int i = 0; i < values.rows; ++i)
      for (int j = 0; j < values.cols; ++j)
        if (const float v = values.at<float>(i, j); std::isfinite(v)) pic.at<cv::Vec3b>(i, j) = colours[static_cast<std::size_t>(v)];
    return withLegend(mapCellsEnlarged(pic), pc.classNames, colours);
  }
  double lo = 0, hi = 1;
  std::string label = name;
  if (name == "elevation") {
    std::tie(lo, hi) = displayRange(values);
    label = "elevation (m)";
  } else if (name == "obstacle_height" || name == "vegetation_height") {
    hi = std::max(0.5, finitePercentile(values, 0.99));
    label = name + " (m)";
  } else if (name == "points") {
    hi = std::max(1.0, finitePercentile(values, 0.99));
    label = "points per cell";
  } else if (name == "vegetation") {
    label = "vegetation share";
  }
  if (hi <= lo) hi = lo + 1e-3;
  cv::Mat shown = values.clone();
  if (name == "points") shown.setTo(std::numeric_limits<float>::quiet_NaN(), values == 0);
  return withColourBar(mapCellsEnlarged(colourMap(shown, lo, hi)), lo, hi, label);
}

// nav_msgs/OccupancyGrid as JSON: {"header": {"frame_id"}, "info": {resolution, width, height,
// origin {position, orientation}}, "data": [...]} — the message's fields, for a ROS node to fill it.
nlohmann::json mapOccupancyJson(const mapping::OccupancyGrid& o) {
  return {{"header", {{"frame_id", o.frameId}}},
          {"info",
           {{"resolution", o.resolution},
            {"width", o.width},
            {"height", o.height},
            {"origin",
             {{"position", {{"x", o.originX}, {"y", o.originY}, {"z", 0.0}}},
              {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}}}}},
          {"data", o.data}};
}

// The occupancy grid as map_server draws it: +x right, +y up; free white, occupied black, costs in
// between grey-green, unknown mid grey.
cv::Mat mapOccupancyPicture(const mapping::OccupancyGrid& o) {
  cv::Mat pic(o.height, o.width, CV_8UC3);
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const int v = o.at(x, y);
      cv::Vec3b c(128, 128, 128);
      if (v >= 0) {
        const auto shade = static_cast<unsigned char>(255 - v * 255 / 100);
        c = v == 0 || v == 100 ? cv::Vec3b(shade, shade, shade) : cv::Vec3b(shade / 2, shade, shade / 2);
      }
      pic.at<cv::Vec3b>(o.height - 1 - y, x) = c;
    }
  return mapCellsEnlarged(pic);
}

void runMap(const MapOptions& o, Context& ctx) {
  const MapSettings s = mapSettings(o);
#ifndef SYLVA_HAVE_ROS1
  if (!o.bag.empty()) throw Error("--bag", "this sylva was built without ROS 1 (rosbag); see docs/cli.md \"bag\"");
#endif
  if (!o.bag.empty() && (o.topic.empty() || o.topic.front() != '/'))
    throw Error("--topic", "expected a global ROS topic name starting with '/', got '" + o.topic + "'");
  if (!o.bag.empty() && !(o.stamp >= 0.0 && o.stamp < 4294967295.0))
    throw Error("--stamp", "expected seconds since the epoch in [0, 2^32), got " + std::to_string(o.stamp));
  if (o.labels.empty() && (!o.grouping.empty() || !o.classes.empty() || !o.vegetationClasses.empty()))
    throw Error("--labels", "--grouping, --classes and --vegetation-classes describe a --labels file");
  const fs::path out(o.out);
  prepareOutputFolder(out, o.rerun, "map");
  const auto t0 = std::chrono::steady_clock::now();
  const PointCloud cloud = io::readPointCloud(o.cloud);
  const mapping::PointClasses pc = o.labels.empty() ? mapping::PointClasses{} : readPointClasses(o, cloud.size());
  const double readMs = millisecondsSince(t0);
  const mapping::TerrainMap tm = mapping::buildTerrainMap(cloud, pc, s.geometry, s.terrain);
  if (tm.pointsInMap == 0) {
    std::size_t finite = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      finite += std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]) && std::isfinite(cloud.z[i]);
    if (finite == 0)
      throw Error(o.cloud, "none of the " + std::to_string(cloud.size()) +
                               " points has finite x, y, z (NaN or Inf everywhere): nothing to map");
    throw Error(o.cloud, "no point of the " + std::to_string(cloud.size()) + "-point cloud lies inside the " +
                             std::to_string(s.geometry.lengthX) + " x " + std::to_string(s.geometry.lengthY) +
                             " m map (check --centre and --length)");
  }
  const auto t1 = std::chrono::steady_clock::now();
  const mapping::OccupancyGrid occ = mapping::toOccupancyGrid(tm.map, s.occupancy);
  const double occupancyMs = millisecondsSince(t1);
  throwIfInterrupted();
  std::vector<Product> products;
  nlohmann::json outputs = nlohmann::json::object();
  std::vector<std::pair<std::string, fs::path>> files;
  for (const std::string& name : tm.map.layers()) {
    products.push_back(imageProduct(out / (name + ".tiff"), tm.map.toImage(name)));
    products.push_back(imageProduct(out / (name + ".png"), mapLayerPicture(tm.map, name, pc)));
    files.emplace_back(name, out / (name + ".tiff"));
    files.emplace_back(name + "_picture", out / (name + ".png"));
  }
  const std::string occText = mapOccupancyJson(occ).dump();
  products.push_back({out / "occupancy.json", [occText](const fs::path& p) { io::writeFileAtomic(p, occText + "\n"); }});
  products.push_back(imageProduct(out / "occupancy.png", mapOccupancyPicture(occ)));
  files.emplace_back("occupancy", out / "occupancy.json");
  files.emplace_back("occupancy_picture", out / "occupancy.png");
#ifdef SYLVA_HAVE_ROS1
  if (!o.bag.empty()) {
    // The message is built now, so a failure to build it writes nothing; rosbag refuses a receipt
    // time before ros::TIME_MIN, so stamp 0 is recorded at 1 ns (the header keeps the stamp).
    const ros1::GridMapMessage message = ros1::toGridMapMessage(tm.map, ::ros::Time(o.stamp));
    const ::ros::Time receipt = std::max(::ros::Time(o.stamp), ::ros::TIME_MIN);
    const std::string topic = o.topic;
    products.push_back({fs::path(o.bag), [message, receipt, topic](const fs::path& p) {
                          ros1::writeBagAtomically(p, [&](rosbag::Bag& bag) { bag.write(topic, receipt, message); });
                        }});
    files.emplace_back("grid_map_bag", fs::path(o.bag));
  }
#endif
  const auto t2 = std::chrono::steady_clock::now();
  writeAllOrNothing(products);
  const double writeMs = millisecondsSince(t2);

  int occupied = 0, free = 0, costly = 0, unknown = 0;
  for (std::int8_t v : occ.data) {
    if (v < 0) ++unknown;
    else if (v == 100) ++occupied;
    else if (v == 0) ++free;
    else ++costly;
  }
  RunReport report("map", out);
  report.parameters() = {{"cloud", o.cloud},
                         {"labels", o.labels},
                         {"grouping", o.grouping},
                         {"classes", pc.classNames},
                         {"geometry", mapping::GridGeometry::table().toJson(s.geometry)},
                         {"terrain", mapping::TerrainMapParams::table().toJson(s.terrain)},
                         {"occupancy", mapping::OccupancyParams::table().toJson(s.occupancy)}};
  nlohmann::json vegetation = nlohmann::json::array();
  for (std::size_t k = 0; k < pc.classNames.size(); ++k)
    if (pc.vegetationClass[k]) vegetation.push_back(pc.classNames[k]);
  report.parameters()["vegetationClasses"] = vegetation;
  report.setPlanned(1);
  report.addItem(inputId(o.cloud),
                 {{"points", cloud.size()},
                  {"points_in_map", tm.pointsInMap},
                  {"rows", s.geometry.rows()},
                  {"cols", s.geometry.cols()},
                  {"layers", tm.map.layers()},
                  {"cells", {{"occupied", occupied}, {"free", free}, {"vegetation_cost", costly}, {"unknown", unknown}}},
                  {"timings", tm.timings.toJson()}},
                 files);
  report.addStage("read", readMs);
  for (const StageTiming& st : tm.timings.stages()) report.addStage(st.name, st.ms.value_or(0.0));
  report.addStage("occupancy", occupancyMs);
  report.addStage("write", writeMs);
  report.write();
  if (!ctx.quiet)
    std::fprintf(stderr, "%s: %zu of %zu points in a %dx%d map (%g m cells): %d occupied, %d tall vegetation, %d free, %d unknown cells\n",
                 o.cloud.c_str(), tm.pointsInMap, cloud.size(), s.geometry.rows(), s.geometry.cols(),
                 s.geometry.resolution, occupied, costly, free, unknown);
}

}  // namespace

void registerMapCommand(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<MapOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map", "2.5D grid map of a (classified) lidar cloud for planners: layers as TIFF + PNG, occupancy grid, report.json");
  cmd->add_option("--cloud", o->cloud, "Point cloud in the map's frame: KITTI .bin, PLY, PCD or Oakland ASCII")->required();
  cmd->add_option("--labels", o->labels,
                  "Per-point classes: a .label file (uint32 per point), e.g. from sylva classify cloud");
  cmd->add_option("--grouping", o->grouping,
                  "Read --labels as dataset ids through this label grouping (built-in name or YAML), e.g. "
                  "rellis-structure");
  cmd->add_option("--classes", o->classes,
                  "Class names of the label values 0, 1, ... (default: from the classify report.json beside --labels)")
      ->excludes("--grouping");
  cmd->add_option("--vegetation-classes", o->vegetationClasses,
                  "Classes that are vegetation (default: those named vegetation, scatter, grass, bush, tree, ...)");
  cmd->add_option("--resolution", o->resolution, "Cell side, m")->capture_default_str();
  cmd->add_option("--length", o->length, "Map extent along x (and y unless --length-y), m")->capture_default_str();
  cmd->add_option("--length-y", o->lengthY, "Map extent along y, m (default: --length)");
  cmd->add_option("--centre", o->centre, "Map centre X,Y in the cloud's frame, m (default 0,0)");
  cmd->add_option("--frame-id", o->frameId, "Frame id written into the occupancy grid")->capture_default_str();
  cmd->add_option("--set", o->sets, "Override a parameter, e.g. --set map.obstacleHeight=0.25 (repeatable)");
  cmd->add_option("--bag", o->bag,
                  "Also write the map as one grid_map_msgs/GridMap message into this new .bag file (needs ROS 1)");
  cmd->add_option("--topic", o->topic, "Topic of the GridMap message in --bag")->capture_default_str();
  cmd->add_option("--stamp", o->stamp, "Header stamp of the GridMap message, s since the epoch")->capture_default_str();
  cmd->add_option("-o,--out", o->out, "Output folder (new or empty; see --overwrite)")->required();
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer("Parameters (--set map.KEY=VALUE):\n" + mapping::TerrainMapParams::table().helpText("map") +
              mapping::OccupancyParams::table().helpText("map") +
              "\nLayers (OUT/<layer>.tiff float32, NaN = no data, row i / column j = grid_map index (i, j): top "
              "row +x, left column +y;\nOUT/<layer>.png): points, elevation, obstacle_height, and with "
              "--labels vegetation_height, vegetation, structure.\nOUT/occupancy.json is a nav_msgs/OccupancyGrid "
              "(data row-major, x fastest, origin the -x/-y corner). docs/methods.md \"mapping\".\n\n"
              "Examples:\n"
              "  sylva map --cloud ../shared/data/rellis3d-example/000104.bin "
              "--labels ../shared/data/rellis3d-example/000104.label --grouping rellis-structure --out map-rellis\n"
              "  sylva map --cloud ../shared/data/rellis3d-example/000104.bin --resolution 0.5 --length 60 --out map-plain"
#ifdef SYLVA_HAVE_ROS1
              "\n  sylva map --cloud ../shared/data/rellis3d-example/000104.bin --labels ../shared/data/rellis3d-example/000104.label "
              "--grouping rellis-structure --out map-rellis-bag --bag map-rellis-bag/grid_map.bag"
#endif
  );
  cmd->callback([o, &ctx]() { runMap(*o, ctx); });
}

}  // namespace sylva::cli
