// sylva_ros — the ROS 1 node (issue 20 part 1): sylva's vegetation detector and cloud classifier
// on live topics. An adapter at the edge: it converts messages (sylva_ros1), calls the library and
// publishes; no method code lives here.
//
// Subscribes (remap them in the launch file):
//   image        sensor_msgs/Image  colour (rgb8, bgr8, rgba8, bgra8, rgb16, bgr16) or 4-channel
//                                   R,G,B,NIR (8UC4 / 16UC4)
//   nir          sensor_msgs/Image  mono8 / mono16 NIR registered to `image` (with ~use_nir), paired
//                                   with `image` by message_filters' approximate-time policy
//   camera_info  sensor_msgs/CameraInfo  checked against the image size (a mismatch is logged)
//   points       sensor_msgs/PointCloud2 (x, y, z [+ intensity]), when ~model is set
// Publishes (in the node's namespace, ~):
//   ~mask (mono8, 255 = vegetation), ~score (32FC1) with the image's header;
//   ~cloud (the scan + UINT32 `label`, 65535 = unclassified) and ~grid_map
//   (grid_map_msgs/GridMap, the layers of `sylva map`) with the scan's header.
// Parameters (private): ~method (the CLI's method-spec grammar, default "spreading"), ~model (a
// cloud model document, e.g. data/models/rellis-ouster-structure/model.json; empty = no cloud
// processing), ~organise ("none" | "ouster"), ~use_nir (false), ~resolution (0.2 m), ~length (40 m),
// ~queue (1: the newest message waits, older ones are dropped while a frame is in work).
// Images and scans run on two threads (one callback queue each), so a slow scan never delays an
// image. A message that cannot be used (unsupported encoding, a cloud without x/y/z, a size
// mismatch) is one ROS_ERROR line; the node keeps running. Counts are logged at shutdown.
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>

#include "cloud_support.hpp"
#include "sylva/core/error.hpp"
#include "sylva/mapping/terrain_map.hpp"
#include "sylva/terrain/cloud_model.hpp"
#include "sylva/vegetation/detector.hpp"
#include "sylva_ros/grid_map_message.hpp"
#include "sylva_ros/message_conversions.hpp"
#include "sylva_ros/ros_messages.hpp"

namespace sylva::ros1 {
namespace {

using SyncPolicy = message_filters::sync_policies::ApproximateTime<msg::Image, msg::Image>;

class SylvaNode {
 public:
  SylvaNode(::ros::NodeHandle& nh, ::ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
    pnh_.param<std::string>("method", method_, "spreading");
    pnh_.param<std::string>("model", model_, "");
    pnh_.param<std::string>("organise", organise_, "none");
    pnh_.param<bool>("use_nir", useNir_, false);
    pnh_.param<double>("resolution", geometry_.resolution, 0.2);
    pnh_.param<double>("length", geometry_.lengthX, 40.0);
    pnh_.param<int>("queue", queue_, 1);
    geometry_.lengthY = geometry_.lengthX;
    geometry_.validate();
    if (organise_ != "none" && organise_ != "ouster") throw Error("~organise", "expected none or ouster, got '" + organise_ + "'");
    if (queue_ < 1) throw Error("~queue", "expected at least 1");
    detector_ = vegetation::makeDetector(method_);
    maskPub_ = pnh_.advertise<msg::Image>("mask", 2);
    scorePub_ = pnh_.advertise<msg::Image>("score", 2);
    cloudPub_ = pnh_.advertise<msg::PointCloud2>("cloud", 2);
    gridPub_ = pnh_.advertise<GridMapMessage>("grid_map", 2);

    imageNh_.setCallbackQueue(&imageQueue_);
    cloudNh_.setCallbackQueue(&cloudQueue_);
    if (useNir_) {
      imageSub_ = std::make_unique<message_filters::Subscriber<msg::Image>>(imageNh_, "image", static_cast<std::uint32_t>(queue_));
      nirSub_ = std::make_unique<message_filters::Subscriber<msg::Image>>(imageNh_, "nir", static_cast<std::uint32_t>(queue_));
      sync_ = std::make_unique<message_filters::Synchronizer<SyncPolicy>>(SyncPolicy(10), *imageSub_, *nirSub_);
      sync_->registerCallback(&SylvaNode::onImagePair, this);
    } else {
      plainImageSub_ = imageNh_.subscribe<msg::Image>("image", static_cast<std::uint32_t>(queue_), &SylvaNode::onImage, this);
    }
    infoSub_ = imageNh_.subscribe<msg::CameraInfo>("camera_info", 1, &SylvaNode::onCameraInfo, this);
    if (!model_.empty()) {
      cloudModel_ = cli::loadCloudModel(model_);
      cloudSub_ = cloudNh_.subscribe<msg::PointCloud2>("points", static_cast<std::uint32_t>(queue_), &SylvaNode::onCloud, this);
    }
    ROS_INFO_STREAM("sylva_ros: method " << method_ << (useNir_ ? " (colour + NIR)" : "") << ", cloud model "
                                         << (model_.empty() ? std::string("none") : model_) << ", organise " << organise_);
  }

  // Two threads: one serves the image queue, one the cloud queue.
  void spin() {
    ::ros::AsyncSpinner images(1, &imageQueue_), clouds(1, &cloudQueue_);
    images.start();
    clouds.start();
    ::ros::waitForShutdown();
    ROS_INFO_STREAM("sylva_ros: " << imagesDone_ << " image(s), " << cloudsDone_ << " scan(s) processed, " << rejected_
                                  << " message(s) rejected");
  }

 private:
  void onCameraInfo(const msg::CameraInfoConstPtr& info) { cameraInfo_ = info; }

  void onImage(const msg::ImageConstPtr& image) { process(*image, nullptr); }
  void onImagePair(const msg::ImageConstPtr& image, const msg::ImageConstPtr& nir) { process(*image, nir.get()); }

  void process(const msg::Image& image, const msg::Image* nir) {
    try {
      const auto info = cameraInfo_;
      if (info && (info->width != image.width || info->height != image.height))
        throw Error("camera_info", "is " + std::to_string(info->width) + " x " + std::to_string(info->height) +
                                       ", the image " + std::to_string(image.width) + " x " + std::to_string(image.height));
      const vegetation::VegetationDetection det = detector_->detect(imageFromMessages(image, nir));
      maskPub_.publish(maskMessage(det.mask, image.header));
      if (!det.score.empty()) scorePub_.publish(scoreMessage(det.score, image.header));
      ++imagesDone_;
    } catch (const std::exception& e) {
      reject("image", e);
    }
  }

  void onCloud(const msg::PointCloud2ConstPtr& in) {
    try {
      const PointCloud cloud = cloudFromMessage(*in);
      if (cloud.size() == 0) throw Error("sensor_msgs/PointCloud2", "empty point cloud (0 points)");
      const terrain::CloudClassification res = cli::classifyCloud(
          *cloudModel_, cloud, organise_ == "ouster" ? io::CloudLayout::Ouster64 : io::CloudLayout::Unorganised);
      std::vector<std::uint32_t> labels(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i)
        labels[i] = res.classOfPoint[i] < 0 ? terrain::kUnclassifiedLabel : static_cast<std::uint32_t>(res.classOfPoint[i]);
      cloudPub_.publish(labelledCloudMessage(*in, labels));
      mapping::GridGeometry g = geometry_;
      if (!in->header.frame_id.empty()) g.frameId = toStd(in->header.frame_id);
      const mapping::TerrainMap tm = mapping::buildTerrainMap(
          cloud, {res.classOfPoint, res.classNames, mapping::vegetationByName(res.classNames)}, g, {});
      gridPub_.publish(toGridMapMessage(tm.map, in->header.stamp));
      ++cloudsDone_;
    } catch (const std::exception& e) {
      reject("points", e);
    }
  }

  void reject(const char* topic, const std::exception& e) {
    ++rejected_;
    const auto* se = dynamic_cast<const Error*>(&e);
    ROS_ERROR_STREAM("sylva_ros: " << topic << ": " << (se ? se->subject() + ": " + se->problem() : std::string(e.what()))
                                   << " (message skipped)");
  }

  ::ros::NodeHandle& nh_;
  ::ros::NodeHandle& pnh_;
  ::ros::NodeHandle imageNh_, cloudNh_;
  ::ros::CallbackQueue imageQueue_, cloudQueue_;
  std::string method_, model_, organise_;
  bool useNir_ = false;
  int queue_ = 1;
  mapping::GridGeometry geometry_;
  std::unique_ptr<vegetation::Detector> detector_;
  std::unique_ptr<terrain::CloudClassifier> cloudModel_;
  ::ros::Publisher maskPub_, scorePub_, cloudPub_, gridPub_;
  ::ros::Subscriber plainImageSub_, infoSub_, cloudSub_;
  std::unique_ptr<message_filters::Subscriber<msg::Image>> imageSub_, nirSub_;
  std::unique_ptr<message_filters::Synchronizer<SyncPolicy>> sync_;
  msg::CameraInfoConstPtr cameraInfo_;
  std::atomic<std::size_t> imagesDone_{0}, cloudsDone_{0}, rejected_{0};
};

}  // namespace
}  // namespace sylva::ros1

int main(int argc, char** argv) {
  ::ros::init(argc, argv, "sylva_ros");
  ::ros::NodeHandle nh, pnh("~");
  try {
    sylva::ros1::SylvaNode node(nh, pnh);
    node.spin();
  } catch (const sylva::Error& e) {
    ROS_FATAL_STREAM("sylva_ros: " << e.subject() << ": " << e.problem());
    return 1;
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("sylva_ros: " << e.what());
    return 1;
  }
  return 0;
}
