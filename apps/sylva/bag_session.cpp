// The message loop of `sylva bag` (contract in bag_command.cpp / docs/cli.md "bag").
#include "bag_session.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "bag_output.hpp"
#include "cli_util.hpp"
#include "cloud_support.hpp"
#include "interrupt.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/mapping/terrain_map.hpp"
#include "sylva/terrain/cloud_model.hpp"
#include "sylva/vegetation/detector.hpp"
#include "sylva_ros/message_conversions.hpp"

namespace sylva::cli {

namespace {

namespace fs = std::filesystem;

const char* const kImageType = "sensor_msgs/Image";
const char* const kCloudType = "sensor_msgs/PointCloud2";

struct BagTopic {
  std::string type;
  std::size_t messages = 0;
};

std::map<std::string, BagTopic> bagTopicList(const rosbag::Bag& bag) {
  std::map<std::string, BagTopic> topics;
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections()) topics[c->topic].type = c->datatype;
  for (auto& [name, t] : topics) t.messages = rosbag::View(bag, rosbag::TopicQuery(name)).size();
  return topics;
}

// Every named topic exists with the right type, or one error listing what the bag has.
void checkBagTopic(const std::string& in, const std::map<std::string, BagTopic>& topics, const std::string& topic,
                   const std::string& type, const std::string& option) {
  if (topic.empty()) return;
  const auto it = topics.find(topic);
  if (it == topics.end()) {
    std::string have;
    for (const auto& [name, t] : topics)
      have += (have.empty() ? "" : ", ") + name + " (" + t.type + ", " + std::to_string(t.messages) + ")";
    throw Error(in, "no topic '" + topic + "' (" + option + "); the bag has " + (have.empty() ? std::string("no topics") : have));
  }
  if (it->second.type != type)
    throw Error(in, "topic '" + topic + "' holds " + it->second.type + ", " + option + " needs " + type);
}

// "/camera/rgb" at 12.000000345 s -> "camera_rgb_12_000000345": a file-name-safe, unique id.
std::string bagItemId(const std::string& topic, const ::ros::Time& stamp) {
  std::string t;
  for (char c : topic) t += (c == '/' || c == ' ') ? '_' : c;
  while (!t.empty() && t.front() == '_') t.erase(t.begin());
  char buf[40];
  std::snprintf(buf, sizeof buf, "_%u_%09u", stamp.sec, stamp.nsec);
  return t + buf;
}

// Header stamps of the NIR topic, to pair each colour image with the nearest one within --slop.
struct NirIndex {
  std::vector<std::pair<double, ::ros::Time>> stampAndReceipt;  // sorted by stamp
  std::optional<::ros::Time> nearest(double stamp, double slop) const {
    std::optional<::ros::Time> best;
    double bestGap = slop;
    for (const auto& [s, t] : stampAndReceipt)
      if (std::fabs(s - stamp) <= bestGap) {
        bestGap = std::fabs(s - stamp);
        best = t;
      }
    return best;
  }
};

NirIndex indexNirTopic(const rosbag::Bag& bag, const std::string& topic) {
  NirIndex idx;
  if (topic.empty()) return idx;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topic)))
    if (const auto img = m.instantiate<ros1::msg::Image>()) idx.stampAndReceipt.emplace_back(img->header.stamp.toSec(), m.getTime());
  return idx;
}

ros1::msg::ImageConstPtr nirMessageAt(const rosbag::Bag& bag, const std::string& topic, ::ros::Time receipt, double stamp) {
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topic), receipt, receipt))
    if (auto img = m.instantiate<ros1::msg::Image>(); img && img->header.stamp.toSec() == stamp) return img;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topic), receipt, receipt))
    if (auto img = m.instantiate<ros1::msg::Image>()) return img;
  return nullptr;
}

// The first message of each named topic converts, or the run stops before writing anything with
// one line naming the topic (an unsupported encoding or a cloud without x/y/z fails every message).
void checkFirstMessages(const std::string& in, const rosbag::Bag& bag, const BagOptions& o) {
  const auto first = [&bag](const std::string& topic) -> std::optional<rosbag::MessageInstance> {
    rosbag::View v(bag, rosbag::TopicQuery(topic));
    if (v.begin() == v.end()) return std::nullopt;
    return *v.begin();
  };
  try {
    if (!o.imageTopic.empty())
      if (auto m = first(o.imageTopic)) ros1::imageFromMessages(*m->instantiate<ros1::msg::Image>());
    if (!o.nirTopic.empty())
      if (auto m = first(o.nirTopic)) {
        const auto nir = m->instantiate<ros1::msg::Image>();
        const std::string e = ros1::toStd(nir->encoding);
        if (e != "mono8" && e != "mono16" && e != "8UC1" && e != "16UC1")
          throw Error("sensor_msgs/Image", "NIR encoding '" + e + "' is not supported (mono8, mono16, 8UC1, 16UC1)");
      }
    if (!o.cloudTopic.empty())
      if (auto m = first(o.cloudTopic)) ros1::cloudFromMessage(*m->instantiate<ros1::msg::PointCloud2>());
  } catch (const Error& e) {
    throw Error(in, e.problem());
  } catch (const rosbag::BagException& e) {
    throw Error(in, e.what());
  }
}

}  // namespace

void runBag(const BagOptions& o, Context& ctx) {
  if (o.imageTopic.empty() && o.cloudTopic.empty()) throw Error("--image-topic", "give --image-topic and / or --cloud-topic");
  if (!o.nirTopic.empty() && o.imageTopic.empty()) throw Error("--nir-topic", "pairs with --image-topic, which is missing");
  if (!o.cloudTopic.empty() && o.model.empty()) throw Error("--model", "--cloud-topic needs a cloud model (--model NAME|FILE)");
  if (o.cloudTopic.empty() && !o.model.empty()) throw Error("--model", "a cloud model needs --cloud-topic");
  if (o.organise != "none" && o.organise != "ouster") throw Error("--organise", "expected none or ouster, got '" + o.organise + "'");
  if (!(o.slop >= 0.0 && o.slop < 10.0)) throw Error("--slop", "expected seconds in [0, 10)");
  if (o.checkpoint < 1) throw Error("--checkpoint", "expected at least 1 message");
  if (o.prefix.empty() || o.prefix.front() != '/') throw Error("--prefix", "expected a topic namespace starting with '/'");
  mapping::GridGeometry geometry;
  geometry.resolution = o.resolution;
  geometry.lengthX = geometry.lengthY = o.length;
  try {
    geometry.validate();
  } catch (const Error& e) {
    throw Error(e.subject() == "map.resolution" ? "--resolution" : "--length", e.problem());
  }

  std::unique_ptr<vegetation::Detector> detector;
  if (!o.imageTopic.empty()) {
    try {
      detector = vegetation::makeDetector(o.method);
    } catch (const Error& e) {
      throw Error("--method", "'" + o.method + "': " + e.problem());
    }
  }
  std::unique_ptr<terrain::CloudClassifier> model;
  fs::path modelPath;
  if (!o.cloudTopic.empty()) {
    modelPath = modelFile(o.model);
    model = loadCloudModel(modelPath);
    reuseFreedMemory();
  }
  const io::CloudLayout layout = o.organise == "ouster" ? io::CloudLayout::Ouster64 : io::CloudLayout::Unorganised;

  rosbag::Bag bag;
  try {
    bag.open(o.in, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw Error(o.in, std::string("not a readable ROS 1 bag: ") + e.what());
  }
  const std::map<std::string, BagTopic> topics = bagTopicList(bag);
  checkBagTopic(o.in, topics, o.imageTopic, kImageType, "--image-topic");
  checkBagTopic(o.in, topics, o.nirTopic, kImageType, "--nir-topic");
  checkBagTopic(o.in, topics, o.cloudTopic, kCloudType, "--cloud-topic");
  checkFirstMessages(o.in, bag, o);
  const NirIndex nirIndex = indexNirTopic(bag, o.nirTopic);

  std::vector<std::string> wanted;
  for (const std::string* t : {&o.imageTopic, &o.cloudTopic})
    if (!t->empty()) wanted.push_back(*t);
  rosbag::View view(bag, rosbag::TopicQuery(wanted));
  const std::size_t total = view.size();

  BagOutputSettings s;
  s.out = o.out;
  s.input = o.in;
  s.prefix = o.prefix;
  s.rerun = o.rerun;
  s.checkpoint = o.checkpoint;
  s.settings = {{"input", fs::absolute(o.in).lexically_normal().string()},
                {"image_topic", o.imageTopic},
                {"nir_topic", o.nirTopic},
                {"cloud_topic", o.cloudTopic},
                {"method", o.method},
                {"model", modelPath.string()},
                {"organise", o.organise},
                {"prefix", o.prefix},
                {"slop", o.slop},
                {"resolution", o.resolution},
                {"length", o.length}};
  s.parameters = s.settings;
  if (detector) s.parameters["method_parameters"] = detector->parameters();
  const bool toBag = endsWithIgnoreCase(o.out, ".bag");
  std::unique_ptr<BagRunOutput> output = toBag ? makeBagFileOutput(s) : makeFolderOutput(s, total);
  const std::size_t skip = output->resume();

  Progress progress(total - std::min(skip, total), ctx, "messages");
  std::set<std::string> ids;
  std::size_t index = 0;
  bool interrupted = false;
  for (const rosbag::MessageInstance& mi : view) {
    if (++index <= skip) continue;
    if (interruptRequested()) {
      interrupted = true;
      break;
    }
    std::string id = mi.getTopic() + "@" + std::to_string(mi.getTime().toSec());
    try {
      if (mi.getTopic() == o.imageTopic) {
        const auto img = mi.instantiate<ros1::msg::Image>();
        if (!img) throw Error(kImageType, "the message does not deserialise as " + std::string(kImageType));
        id = bagItemId(mi.getTopic(), img->header.stamp);
        for (int k = 2; ids.count(id); ++k) id = bagItemId(mi.getTopic(), img->header.stamp) + "_" + std::to_string(k);
        ids.insert(id);
        if (!output->finished(id)) {
          ros1::msg::ImageConstPtr nir;
          if (!o.nirTopic.empty()) {
            const auto at = nirIndex.nearest(img->header.stamp.toSec(), o.slop);
            if (!at) throw Error(o.nirTopic, "no NIR image within --slop " + std::to_string(o.slop) + " s of this image's stamp");
            nir = nirMessageAt(bag, o.nirTopic, *at, img->header.stamp.toSec());
          }
          const MultispectralImage image = ros1::imageFromMessages(*img, nir.get());
          const vegetation::VegetationDetection det = detector->detect(image);
          ImageResult r;
          r.id = id;
          r.topic = mi.getTopic();
          r.header = img->header;
          r.receiptS = mi.getTime().toSec();
          r.mask = det.mask;
          r.score = det.score;
          r.info = {{"topic", r.topic},
                    {"stamp", img->header.stamp.toSec()},
                    {"vegetation_fraction", cv::countNonZero(det.mask) / static_cast<double>(det.mask.total())},
                    {"ms", det.milliseconds}};
          output->image(r);
        }
      } else {
        const auto msg = mi.instantiate<ros1::msg::PointCloud2>();
        if (!msg) throw Error(kCloudType, "the message does not deserialise as " + std::string(kCloudType));
        id = bagItemId(mi.getTopic(), msg->header.stamp);
        for (int k = 2; ids.count(id); ++k) id = bagItemId(mi.getTopic(), msg->header.stamp) + "_" + std::to_string(k);
        ids.insert(id);
        if (!output->finished(id)) {
          const PointCloud cloud = ros1::cloudFromMessage(*msg);
          if (cloud.size() == 0) throw Error(kCloudType, "empty point cloud (0 points)");
          const auto t0 = std::chrono::steady_clock::now();
          const terrain::CloudClassification res = classifyCloud(*model, cloud, layout);
          const double ms = millisecondsSince(t0);
          CloudResult r;
          r.id = id;
          r.topic = mi.getTopic();
          r.input = msg.get();
          r.receiptS = mi.getTime().toSec();
          r.labels.resize(cloud.size());
          std::vector<std::uint64_t> counts(res.classNames.size(), 0);
          for (std::size_t i = 0; i < cloud.size(); ++i) {
            const int k = res.classOfPoint[i];
            r.labels[i] = k < 0 ? terrain::kUnclassifiedLabel : static_cast<std::uint32_t>(k);
            if (k >= 0) ++counts[static_cast<std::size_t>(k)];
          }
          std::optional<mapping::TerrainMap> tm;
          if (toBag) {
            mapping::PointClasses pc{res.classOfPoint, res.classNames, mapping::vegetationByName(res.classNames)};
            mapping::GridGeometry g = geometry;
            g.frameId = msg->header.frame_id.empty() ? std::string("base_link") : ros1::toStd(msg->header.frame_id);
            tm = mapping::buildTerrainMap(cloud, pc, g, {});
            r.map = &tm->map;
          }
          nlohmann::json perClass = nlohmann::json::object();
          for (std::size_t k = 0; k < counts.size(); ++k) perClass[res.classNames[k]] = counts[k];
          r.info = {{"topic", r.topic}, {"stamp", msg->header.stamp.toSec()}, {"points", cloud.size()},
                    {"class_counts", perClass}, {"classes", res.classNames}, {"ms", ms}};
          output->cloud(r);
        }
      }
    } catch (const Error& e) {
      // One line per bad message, naming the bag, the topic and the stamp; the run goes on.
      const Error located(o.in, mi.getTopic() + " message " + std::to_string(index) + " (" + id + "): " +
                                    (e.subject().empty() ? "" : e.subject() + ": ") + e.problem());
      output->failed(id, reportItemError(ctx, {fs::path(o.in)}, located));
    } catch (const rosbag::BagException& e) {
      output->failed(id, reportItemError(ctx, {fs::path(o.in)}, Error(o.in, mi.getTopic() + ": " + e.what())));
    } catch (const std::exception& e) {  // e.g. an OpenCV error on a degenerate frame: skip the message
      output->failed(id, reportItemError(ctx, {fs::path(o.in)}, Error(o.in, mi.getTopic() + " message " + std::to_string(index) +
                                                                              " (" + id + "): " + e.what())));
    }
    output->consumed(index);
    progress.step(id);
  }
  output->finish(!interrupted, ctx);
  if (interrupted)
    throw Interrupted(std::to_string(index - 1) + " of " + std::to_string(total) + " message(s) done; " +
                      (toBag ? o.out + ".partial holds them" : output->where() + " lists them") +
                      " (rerun with --resume to finish)");
  std::printf("sylva bag: %zu message(s) of %s processed into %s\n", total, o.in.c_str(), o.out.c_str());
  std::fflush(stdout);
}

}  // namespace sylva::cli
