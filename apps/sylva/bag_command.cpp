// sylva bag — a recorded .bag processed offline (issue 20 part 2): the vegetation detector on an
// image topic (optionally paired with a NIR topic) and the cloud classifier on a PointCloud2 topic,
// written either into a new bag (mask mono8 + score 32FC1 with the input header, the cloud with a
// `label` field, a grid_map_msgs/GridMap per scan) or into a folder with the files `detect
// vegetation` and `classify cloud` write (<id>_mask.png, <id>_score.tiff, <id>.label, report.json).
//
//   sylva bag --in IN.bag [--image-topic T [--nir-topic T] --method SPEC]
//             [--cloud-topic T --model NAME|FILE [--organise none|ouster]] --out OUT.bag|DIR
//             [--prefix /sylva] [--slop 0.05] [--resolution 0.2] [--length 40] [--checkpoint 50]
//             [--overwrite | --resume]
//
// Resuming: into a folder, --resume keeps the items report.json lists as finished (the rule of every
// batch command). Into a bag, the bag grows as OUT.bag.partial, which is closed (indexed) every
// --checkpoint input messages and on Ctrl-C, with OUT.bag.progress.json saying how many input
// messages it holds; --resume reopens it and continues after them. A run killed hard between two
// checkpoints leaves an unindexed partial bag: --resume says so and --overwrite starts again.
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bag_session.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "interrupt.hpp"
#include "sylva/vegetation/detector.hpp"

namespace sylva::cli {

namespace {

void registerBagOptions(CLI::App& cmd, BagOptions& o) {
  cmd.add_option("--in", o.in, "Input .bag file")->required();
  cmd.add_option("--image-topic", o.imageTopic, "sensor_msgs/Image topic of the colour (or 4-channel R,G,B,NIR) camera");
  cmd.add_option("--nir-topic", o.nirTopic, "sensor_msgs/Image topic of a NIR camera registered to --image-topic");
  cmd.add_option("--cloud-topic", o.cloudTopic, "sensor_msgs/PointCloud2 topic of the lidar");
  cmd.add_option("-o,--out", o.out, "Output: a new .bag file, or a folder (new or empty) for the files detect / classify write")
      ->required();
  cmd.add_option("--method", o.method, "Vegetation method spec, as for detect vegetation: " + vegetation::detectorSpecSummary())
      ->capture_default_str();
  cmd.add_option("--model", o.model,
                 "Cloud model for --cloud-topic: a folder / model.json from sylva train structure or a shipped model (" +
                     shippedModelNames() + ")");
  cmd.add_option("--organise", o.organise, "none | ouster: organise each scan as an Ouster OS1-64 range image "
                                           "(for the organised-scan models, e.g. rellis-ouster-structure)")
      ->capture_default_str();
  cmd.add_option("--prefix", o.prefix, "Namespace of the output topics in an output bag")->capture_default_str();
  cmd.add_option("--slop", o.slop, "Largest header-stamp difference of a colour and a NIR image paired, s")->capture_default_str();
  cmd.add_option("--resolution", o.resolution, "GridMap cell side, m")->capture_default_str();
  cmd.add_option("--length", o.length, "GridMap side, m (centred on the lidar frame's origin)")->capture_default_str();
  cmd.add_option("--checkpoint", o.checkpoint, "Output bag: close and index it every N input messages (resume points)")
      ->capture_default_str();
  addRerunOptions(cmd, o.rerun, true);
}

}  // namespace

void registerBagCommand(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<BagOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bag", "Process a ROS 1 .bag offline: vegetation masks / scores, labelled clouds and grid maps into a new bag or a folder");
  registerBagOptions(*cmd, *o);
  cmd->footer(
      "Output bag topics (PREFIX = --prefix): PREFIX/vegetation/mask (mono8, 255 = vegetation) and\n"
      "PREFIX/vegetation/score (32FC1, NaN = undefined) with each image's header; PREFIX/cloud (the scan with a\n"
      "UINT32 'label' field = class index, 65535 = unclassified) and PREFIX/grid_map (grid_map_msgs/GridMap) per scan.\n"
      "Output folder: <id>_mask.png, <id>_score.tiff per image and <id>.label per scan, id = <topic>_<stamp s>_<ns>,\n"
      "report.json. A missing topic, a PointCloud2 without x/y/z or an unsupported image encoding is one error line.\n"
      "Resume: see docs/cli.md \"bag\".\n\n"
      "Usage on recorded bags (docs/cli.md \"sylva bag\" for the RELLIS-3D bags):\n"
      "  sylva bag --in frames.bag --image-topic /camera/rgb --nir-topic /camera/nir --method spreading --out OUT-bag\n"
      "  sylva bag --in 00000.bag --cloud-topic /os1_cloud_node/points --model rellis-ouster-structure --organise ouster "
      "--out labelled.bag");
  cmd->callback([o, &ctx]() { runBag(*o, ctx); });
}

}  // namespace sylva::cli
