// `sylva bag` as a user runs it, on a bag this test writes with librosbag: a CWFID image as an
// rgb8 colour topic + mono8 NIR topic (two frames) and the RELLIS-3D Ouster scan as a PointCloud2.
// The bag round trip of issue 20: the masks equal `sylva detect vegetation` on the same image
// files and the labels equal `sylva classify cloud` on the same scan, into a folder and into a new
// bag (whose topics keep the input headers and carry a GridMap with the published md5). Bad input
// — a missing topic, a PointCloud2 without x/y/z, an unsupported encoding — is one error line
// naming the bag with nothing written; an interrupted bag run resumes to the same output.
#include <gtest/gtest.h>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <signal.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <map>

#include "../cli/cli_support.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva_ros/grid_map_message.hpp"
#include "sylva_ros/message_conversions.hpp"
#include "sylva_ros/ros_messages.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using BagCli = CliTest;
using ros1::msg::Header;

Header bagHeader(double stamp, const std::string& frame, std::uint32_t seq) {
  Header h;
  h.stamp = ros::Time(stamp);
  h.frame_id = ros1::toRos(frame);
  h.seq = seq;
  return h;
}

// A 480 x 360 crop of CWFID image 002 as an RGB file (red in every colour channel: CWFID has no
// green or blue) and its NIR file; returns {BGR, NIR} as written.
std::pair<cv::Mat, cv::Mat> writeCwfidFrame(const fs::path& rgbPath, const fs::path& nirPath, int shift) {
  const cv::Mat fc = cv::imread((dataPath("cwfid") / "images" / "002_image.png").string(), cv::IMREAD_COLOR);
  const cv::Mat crop = fc(cv::Rect(300 + shift, 250, 480, 360)).clone();
  std::vector<cv::Mat> ch;
  cv::split(crop, ch);  // cwfid layout: channels 0 and 2 = red, 1 = NIR
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{ch[0], ch[0], ch[2]}, bgr);
  cv::imwrite(rgbPath.string(), bgr);
  cv::imwrite(nirPath.string(), ch[1]);
  return {bgr, ch[1]};
}

struct InputBag {
  fs::path bag, rgb[2], nir[2];
  fs::path scan;
};

InputBag writeInputBag(const fs::path& dir, const std::string& name) {
  InputBag in;
  in.bag = dir / name;
  in.scan = dataPath("rellis3d-example") / "000104.bin";
  rosbag::Bag bag(in.bag.string(), rosbag::bagmode::Write);
  for (int k = 0; k < 2; ++k) {
    in.rgb[k] = dir / ("f" + std::to_string(k) + "_rgb.png");
    in.nir[k] = dir / ("f" + std::to_string(k) + "_nir.png");
    const auto [bgr, nir] = writeCwfidFrame(in.rgb[k], in.nir[k], 40 * k);
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    const double stamp = 100.0 + 0.1 * k;
    bag.write("/camera/rgb", ros::Time(stamp + 0.01), ros1::imageMessage(rgb, "rgb8", bagHeader(stamp, "camera", k)));
    // The NIR camera's stamp is 4 ms off: paired within the default --slop.
    bag.write("/camera/nir", ros::Time(stamp + 0.012), ros1::imageMessage(nir, "mono8", bagHeader(stamp + 0.004, "camera", k)));
  }
  const PointCloud scan = io::readPointCloud(in.scan);
  bag.write("/os1/points", ros::Time(100.06), ros1::cloudMessage(scan, bagHeader(100.05, "os1_lidar", 7)));
  bag.close();
  return in;
}

std::vector<std::uint32_t> labelField(const ros1::msg::PointCloud2& m) {
  int offset = -1;
  for (const auto& f : m.fields)
    if (ros1::toStd(f.name) == "label" && f.datatype == ros1::msg::PointField::UINT32) offset = static_cast<int>(f.offset);
  std::vector<std::uint32_t> labels;
  if (offset < 0) return labels;
  for (std::size_t i = 0; i < static_cast<std::size_t>(m.width) * m.height; ++i) {
    std::uint32_t v;
    std::memcpy(&v, m.data.data() + i * m.point_step + static_cast<std::size_t>(offset), 4);
    labels.push_back(v);
  }
  return labels;
}

bool sameMat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST_F(BagCli, RoundTripGivesTheCliLabelsInAFolderAndInABag) {
  SYLVA_REQUIRE_DATA("cwfid");
  SYLVA_REQUIRE_DATA("rellis3d-example");
  const InputBag in = writeInputBag(dir(), "in.bag");
  const std::vector<std::string> common = {"bag", "--in", in.bag.string(), "--image-topic", "/camera/rgb", "--nir-topic",
                                           "/camera/nir", "--cloud-topic", "/os1/points", "--model", "rellis-ouster-structure",
                                           "--organise", "ouster", "--method", "spreading", "-q"};
  std::vector<std::string> toDir = common;
  toDir.insert(toDir.end(), {"--out", path("dir")});
  const CliResult r = run(toDir);
  ASSERT_EQ(r.code, 0) << r.err;

  // The CLI on the same files.
  for (int k = 0; k < 2; ++k) {
    const std::string det = "det" + std::to_string(k);
    const CliResult d = run({"detect", "vegetation", "--input", in.rgb[k].string(), in.nir[k].string(), "--layout", "rgb+nir",
                             "--method", "spreading", "--out", path(det), "-q"});
    ASSERT_EQ(d.code, 0) << d.err;
    const std::string id = k == 0 ? "camera_rgb_100_000000000" : "camera_rgb_100_100000000";
    const cv::Mat fromBag = cv::imread(path("dir/" + id + "_mask.png"), cv::IMREAD_UNCHANGED);
    const cv::Mat fromCli = cv::imread(path(det + "/f" + std::to_string(k) + "_mask.png"), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(fromBag.empty()) << id;
    ASSERT_FALSE(fromCli.empty());
    EXPECT_TRUE(sameMat(fromBag, fromCli)) << id;
    // Not a trivial mask: CWFID crops hold plants and soil.
    EXPECT_GT(cv::countNonZero(fromBag), 1000);
    EXPECT_LT(cv::countNonZero(fromBag), static_cast<int>(fromBag.total()) - 1000);
  }
  const CliResult c = run({"classify", "cloud", "--method", "structure", "--model", "rellis-ouster-structure", "--input",
                           in.scan.string(), "--organise", "ouster", "--out", path("cls"), "-q"});
  ASSERT_EQ(c.code, 0) << c.err;
  const std::vector<std::uint32_t> cliLabels = io::readLabelFile(path("cls/000104.label"), 131072);
  const std::vector<std::uint32_t> bagLabels = io::readLabelFile(path("dir/os1_points_100_050000000.label"), 131072);
  EXPECT_EQ(bagLabels, cliLabels);
  const nlohmann::json rep = readJson(dir() / "dir" / "report.json");
  EXPECT_EQ(rep["command"], "bag");
  EXPECT_EQ(rep["items"].size(), 3u);

  // Into a new bag: the same masks and labels, input headers kept, a GridMap per scan.
  std::vector<std::string> toBag = common;
  toBag.insert(toBag.end(), {"--out", path("out.bag")});
  const CliResult b = run(toBag);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_FALSE(fs::exists(path("out.bag.partial")));
  EXPECT_FALSE(fs::exists(path("out.bag.progress.json")));
  rosbag::Bag out(path("out.bag"), rosbag::bagmode::Read);
  std::map<std::string, int> count;
  for (const rosbag::MessageInstance& m : rosbag::View(out)) {
    ++count[m.getTopic()];
    if (m.getTopic() == "/sylva/vegetation/mask") {
      const auto img = m.instantiate<ros1::msg::Image>();
      ASSERT_TRUE(img);
      EXPECT_EQ(ros1::toStd(img->encoding), "mono8");
      EXPECT_EQ(ros1::toStd(img->header.frame_id), "camera");
      const int k = static_cast<int>(img->header.seq);
      EXPECT_EQ(img->header.stamp, ros::Time(100.0 + 0.1 * k));
      const cv::Mat cli = cv::imread(path("det" + std::to_string(k) + "/f" + std::to_string(k) + "_mask.png"), cv::IMREAD_UNCHANGED);
      EXPECT_TRUE(sameMat(ros1::matFromImageMessage(*img), cli)) << k;
    } else if (m.getTopic() == "/sylva/vegetation/score") {
      const auto img = m.instantiate<ros1::msg::Image>();
      ASSERT_TRUE(img);
      EXPECT_EQ(ros1::toStd(img->encoding), "32FC1");
    } else if (m.getTopic() == "/sylva/cloud") {
      const auto cloud = m.instantiate<ros1::msg::PointCloud2>();
      ASSERT_TRUE(cloud);
      EXPECT_EQ(ros1::toStd(cloud->header.frame_id), "os1_lidar");
      EXPECT_EQ(cloud->header.stamp, ros::Time(100.05));
      EXPECT_EQ(labelField(*cloud), cliLabels);
      EXPECT_EQ(ros1::cloudFromMessage(*cloud).size(), 131072u);
    } else if (m.getTopic() == "/sylva/grid_map") {
      EXPECT_EQ(m.getMD5Sum(), ros1::kGridMapPublishedMd5);
      const auto gm = m.instantiate<ros1::GridMapMessage>();
      ASSERT_TRUE(gm);
      EXPECT_EQ(ros1::toStd(gm->info.header.frame_id), "os1_lidar");
      EXPECT_DOUBLE_EQ(gm->info.resolution, 0.2);
      const mapping::GridMap map = ros1::fromGridMapMessage(*gm);
      EXPECT_EQ(map.geometry().rows(), 200);
      EXPECT_TRUE(map.has("structure"));
      EXPECT_TRUE(map.has("elevation"));
    }
  }
  EXPECT_EQ(count["/sylva/vegetation/mask"], 2);
  EXPECT_EQ(count["/sylva/vegetation/score"], 2);
  EXPECT_EQ(count["/sylva/cloud"], 1);
  EXPECT_EQ(count["/sylva/grid_map"], 1);
}

TEST_F(BagCli, MissingTopicListsWhatTheBagHas) {
  {
    rosbag::Bag bag(path("in.bag"), rosbag::bagmode::Write);
    bag.write("/camera/rgb", ros::Time(1), ros1::imageMessage(cv::Mat(8, 8, CV_8UC3, cv::Scalar(10, 200, 30)), "rgb8", bagHeader(1, "c", 0)));
  }
  const CliResult r = run({"bag", "--in", path("in.bag"), "--image-topic", "/nope", "--method", "index:exg@0.1", "--out", path("o")});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find(path("in.bag") + ": no topic '/nope'"), std::string::npos) << r.err;
  EXPECT_NE(r.errorLines()[0].find("/camera/rgb (sensor_msgs/Image, 1)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("o")) && !fs::is_empty(path("o")));
  const CliResult w = run({"bag", "--in", path("in.bag"), "--cloud-topic", "/camera/rgb", "--model", "oakland-structure", "--out", path("o.bag")});
  EXPECT_EQ(w.code, 1);
  EXPECT_NE(w.err.find("holds sensor_msgs/Image, --cloud-topic needs sensor_msgs/PointCloud2"), std::string::npos) << w.err;
  EXPECT_FALSE(fs::exists(path("o.bag")));
  EXPECT_FALSE(fs::exists(path("o.bag.partial")));
  const CliResult n = run({"bag", "--in", path("missing.bag"), "--image-topic", "/x", "--out", path("o2")});
  EXPECT_EQ(n.code, 1);
  ASSERT_EQ(n.errorLines().size(), 1u) << n.err;
  EXPECT_EQ(n.errorLines()[0].rfind("sylva: error: " + path("missing.bag") + ": ", 0), 0u) << n.err;
}

TEST_F(BagCli, CloudWithoutXyzAndUnsupportedEncodingAreOneErrorLine) {
  {
    rosbag::Bag bag(path("in.bag"), rosbag::bagmode::Write);
    ros1::msg::PointCloud2 c;
    c.header = bagHeader(1, "l", 0);
    c.height = 1;
    c.width = 2;
    ros1::msg::PointField f;
    f.name = "range";
    f.offset = 0;
    f.datatype = ros1::msg::PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
    c.point_step = 4;
    c.row_step = 8;
    c.data.assign(8, 0);
    bag.write("/cloud", ros::Time(1), c);
    ros1::msg::Image im = ros1::imageMessage(cv::Mat(4, 4, CV_8UC2, cv::Scalar(1, 2)), "yuv422", bagHeader(1, "c", 0));
    bag.write("/yuv", ros::Time(1), im);
  }
  const CliResult c = run({"bag", "--in", path("in.bag"), "--cloud-topic", "/cloud", "--model", "oakland-structure", "--out", path("o.bag")});
  EXPECT_EQ(c.code, 1);
  ASSERT_EQ(c.errorLines().size(), 1u) << c.err;
  EXPECT_NE(c.errorLines()[0].find(path("in.bag") + ": no x, y, z fields (fields: range)"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(path("o.bag")));
  EXPECT_FALSE(fs::exists(path("o.bag.partial")));
  const CliResult e = run({"bag", "--in", path("in.bag"), "--image-topic", "/yuv", "--method", "index:exg@0.1", "--out", path("o")});
  EXPECT_EQ(e.code, 1);
  ASSERT_EQ(e.errorLines().size(), 1u) << e.err;
  EXPECT_NE(e.errorLines()[0].find("encoding 'yuv422' is not supported"), std::string::npos) << e.err;
  EXPECT_TRUE(!fs::exists(path("o")) || fs::is_empty(path("o")));
}

// Ctrl-C mid-run leaves OUT.bag.partial + OUT.bag.progress.json; --resume finishes it, and the
// result holds exactly one mask per input image, as an uninterrupted run does.
TEST_F(BagCli, InterruptedBagRunResumes) {
  constexpr int kFrames = 60;
  {
    rosbag::Bag bag(path("in.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < kFrames; ++k) {
      cv::Mat rgb(240, 320, CV_8UC3, cv::Scalar(60, 40, 30));
      cv::circle(rgb, {40 + 4 * k, 120}, 30, cv::Scalar(40, 180, 40), -1);
      bag.write("/camera/rgb", ros::Time(10 + k), ros1::imageMessage(rgb, "rgb8", bagHeader(10 + k, "c", static_cast<std::uint32_t>(k))));
    }
  }
  const std::vector<std::string> args = {"bag", "--in", path("in.bag"), "--image-topic", "/camera/rgb", "--method", "index:exg@0.1",
                                         "--checkpoint", "1", "--out", path("out.bag")};
  const pid_t pid = spawn(args);
  ASSERT_TRUE(waitForFile(path("out.bag.progress.json")));
  ::kill(pid, SIGINT);
  const CliResult first = wait(pid);
  if (first.code == 0) GTEST_SKIP() << "the run finished before the interrupt reached it";
  ASSERT_EQ(first.code, 130) << first.err;
  ASSERT_TRUE(fs::exists(path("out.bag.partial")));
  EXPECT_FALSE(fs::exists(path("out.bag")));
  const CliResult again = run(args);  // without --resume: refused, nothing lost
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("--resume continues it"), std::string::npos) << again.err;
  std::vector<std::string> resume = args;
  resume.push_back("--resume");
  const CliResult r = run(resume);
  ASSERT_EQ(r.code, 0) << r.err;
  rosbag::Bag out(path("out.bag"), rosbag::bagmode::Read);
  std::vector<int> seen(kFrames, 0);
  for (const rosbag::MessageInstance& m : rosbag::View(out, rosbag::TopicQuery("/sylva/vegetation/mask")))
    ++seen[static_cast<std::size_t>(m.instantiate<ros1::msg::Image>()->header.seq)];
  for (int k = 0; k < kFrames; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], 1) << k;
}

}  // namespace
}  // namespace sylva::test
