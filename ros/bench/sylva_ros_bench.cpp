// sylva_ros_bench — latency per message and dropped messages of the sylva_ros node at a camera
// and lidar rate (issue 20: 15 fps 640 x 480 + a 10 Hz scan, organised structure model + spreading).
//
//   build/bin/sylva_ros_bench [--seconds 20] [--fps 15] [--hz 10] [--method spreading]
//       [--model data/models/rellis-ouster-structure/model.json] [--organise ouster]
//       [--scan ../shared/data/rellis3d-example/000104.bin] [--image ../shared/data/cwfid/images/002_image.png]
//
// Starts its own rosmaster (free port) and the node (build/bin/sylva_ros beside this program),
// publishes the image (resized to 640 x 480: colour = the red band in R, G, B; NIR on its own
// topic, paired by the node) and the scan with header stamp = publish time, and receives the
// node's mask and labelled cloud. Latency = receipt time - header stamp (one clock: same
// machine); dropped = published - answered. The node's queues hold one message, so a node slower
// than the input drops the oldest instead of falling behind. Reference, measured in the same run
// before the node starts: the same detector and cloud model called in this process on the same
// image and scan (median of 5) — the work the node must do per message; `latency / direct` is
// the node's overhead plus queueing, and 1000 / direct_ms the rate one core can sustain.
// Prints one JSON object.
#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cloud_support.hpp"
#include "sylva/core/error.hpp"
#include "sylva/vegetation/detector.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva_ros/message_conversions.hpp"
#include "sylva_ros/ros_messages.hpp"
#include "sylva_ros/ros_processes.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sylva::ros1;

struct LatencyLog {
  std::mutex m;
  std::vector<double> ms;
  void add(const ::ros::Time& stamp) {
    const double l = (::ros::Time::now() - stamp).toSec() * 1000.0;
    std::lock_guard<std::mutex> lock(m);
    ms.push_back(l);
  }
  nlohmann::json summary(std::size_t published) {
    std::lock_guard<std::mutex> lock(m);
    std::vector<double> v = ms;
    std::sort(v.begin(), v.end());
    const auto q = [&v](double p) { return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(p * v.size()))]; };
    return {{"published", published}, {"answered", v.size()}, {"dropped", published - std::min(published, v.size())},
            {"latency_ms_median", q(0.5)}, {"latency_ms_p90", q(0.9)}, {"latency_ms_max", v.empty() ? 0.0 : v.back()}};
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> opt = {{"--seconds", "20"},
                                            {"--fps", "15"},
                                            {"--hz", "10"},
                                            {"--method", "spreading"},
                                            {"--model", "data/models/rellis-ouster-structure/model.json"},
                                            {"--organise", "ouster"},
                                            {"--scan", "../shared/data/rellis3d-example/000104.bin"},
                                            {"--image", "../shared/data/cwfid/images/002_image.png"}};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!opt.count(argv[i])) {
      std::fprintf(stderr, "sylva_ros_bench: error: unknown option %s\n", argv[i]);
      return 64;
    }
    opt[argv[i]] = argv[i + 1];
  }
  try {
    const cv::Mat fc = cv::imread(opt["--image"], cv::IMREAD_COLOR);
    if (fc.empty()) throw sylva::Error(opt["--image"], "cannot read the image");
    cv::Mat resized;
    cv::resize(fc, resized, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
    std::vector<cv::Mat> ch;
    cv::split(resized, ch);
    cv::Mat rgb;
    cv::merge(std::vector<cv::Mat>{ch[2], ch[2], ch[2]}, rgb);
    const sylva::PointCloud scan = sylva::io::readPointCloud(opt["--scan"]);

    // The reference: the library on the same inputs, in this process.
    const auto median5 = [](auto&& work) {
      std::vector<double> ms;
      for (int i = 0; i < 5; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        work();
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      std::sort(ms.begin(), ms.end());
      return ms[2];
    };
    const auto detector = sylva::vegetation::makeDetector(opt["--method"]);
    sylva::MultispectralImage direct(rgb.size(), 255.0);
    direct.setBand(sylva::Band::Red, ch[2]);
    direct.setBand(sylva::Band::Green, ch[2]);
    direct.setBand(sylva::Band::Blue, ch[2]);
    direct.setBand(sylva::Band::Nir, ch[1]);
    const double directImageMs = median5([&] { (void)detector->detect(direct); });
    const auto model = sylva::cli::loadCloudModel(opt["--model"]);
    const auto layout = opt["--organise"] == "ouster" ? sylva::io::CloudLayout::Ouster64 : sylva::io::CloudLayout::Unorganised;
    const double directScanMs = median5([&] { (void)sylva::cli::classifyCloud(*model, scan, layout); });

    const fs::path logDir = fs::temp_directory_path() / ("sylva_ros_bench_" + std::to_string(::getpid()));
    fs::create_directories(logDir);
    const std::string uri = "http://127.0.0.1:" + std::to_string(freeTcpPort());
    const pid_t master = spawnProcess({"rosmaster", "--core", "-p", uri.substr(uri.rfind(':') + 1)}, logDir / "master.log");
    std::map<std::string, std::string> remap = {{"__master", uri}};
    ::ros::init(remap, "sylva_ros_bench", ::ros::init_options::NoSigintHandler | ::ros::init_options::NoRosout);
    for (int i = 0; i < 1000 && !::ros::master::check(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const fs::path nodePath = fs::path(argv[0]).parent_path() / "sylva_ros";
    const pid_t node = spawnProcess({nodePath.string(), "__master:=" + uri, "__name:=sylva_bench", "_method:=" + opt["--method"],
                                     "_model:=" + opt["--model"], "_organise:=" + opt["--organise"], "_use_nir:=true",
                                     "image:=/b/image", "nir:=/b/nir", "points:=/b/points"},
                                    logDir / "node.log");
    ::ros::NodeHandle nh;
    ::ros::AsyncSpinner spinner(2);
    spinner.start();
    LatencyLog masks, clouds;
    auto sm = nh.subscribe<msg::Image>("/sylva_bench/mask", 100, [&](const msg::ImageConstPtr& m) { masks.add(m->header.stamp); });
    auto sc = nh.subscribe<msg::PointCloud2>("/sylva_bench/cloud", 100, [&](const msg::PointCloud2ConstPtr& m) { clouds.add(m->header.stamp); });
    auto pi = nh.advertise<msg::Image>("/b/image", 1), pn = nh.advertise<msg::Image>("/b/nir", 1);
    auto pc = nh.advertise<msg::PointCloud2>("/b/points", 1);
    for (int i = 0; i < 3000; ++i) {
      if (pi.getNumSubscribers() && pn.getNumSubscribers() && pc.getNumSubscribers() && sm.getNumPublishers() && sc.getNumPublishers()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::seconds(1));  // the node loads its model
    msg::Header h;
    h.frame_id = "camera";
    msg::Image im = imageMessage(rgb, "rgb8", h), nir = imageMessage(ch[1], "mono8", h);
    msg::Header hc;
    hc.frame_id = "os1_lidar";
    msg::PointCloud2 cloud = cloudMessage(scan, hc);
    const double seconds = std::stod(opt["--seconds"]), fps = std::stod(opt["--fps"]), hz = std::stod(opt["--hz"]);
    std::size_t images = 0, scans = 0;
    const auto start = std::chrono::steady_clock::now();
    auto nextImage = start, nextScan = start;
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= nextImage) {
        im.header.stamp = nir.header.stamp = ::ros::Time::now();
        im.header.seq = nir.header.seq = static_cast<std::uint32_t>(images++);
        pi.publish(im);
        pn.publish(nir);
        nextImage += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / fps));
      }
      if (now >= nextScan) {
        cloud.header.stamp = ::ros::Time::now();
        cloud.header.seq = static_cast<std::uint32_t>(scans++);
        pc.publish(cloud);
        nextScan += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / hz));
      }
      std::this_thread::sleep_until(std::min(nextImage, nextScan));
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));  // let the last answers arrive
    const nlohmann::json out = {{"seconds", seconds}, {"fps", fps}, {"hz", hz}, {"method", opt["--method"]},
                                {"model", opt["--model"]}, {"image", "640x480 rgb8 + mono8 NIR"},
                                {"scan_points", scan.size()}, {"images", masks.summary(images)}, {"scans", clouds.summary(scans)},
                                {"direct_image_ms", directImageMs}, {"direct_scan_ms", directScanMs}};
    spinner.stop();
    ::ros::shutdown();
    stopProcess(node);
    stopProcess(master);
    fs::remove_all(logDir);
    std::printf("%s\n", out.dump(2).c_str());
  } catch (const sylva::Error& e) {
    std::fprintf(stderr, "sylva_ros_bench: error: %s: %s\n", e.subject().c_str(), e.problem().c_str());
    return 1;
  }
  return 0;
}
