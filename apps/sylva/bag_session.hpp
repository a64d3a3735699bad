// The run behind `sylva bag` (bag_command.cpp): options, and the loop over the input bag's
// messages that feeds the vegetation detector and the cloud classifier and hands the results to
// one of two outputs (a new bag, or a run folder). Needs the ROS 1 adapter (ros/): compiled only
// when CMake found it.
#pragma once

#include <string>

#include "command.hpp"
#include "output_folder.hpp"

namespace sylva::cli {

struct BagOptions {
  std::string in;
  std::string imageTopic, nirTopic, cloudTopic;
  std::string out;
  std::string method = "spreading";
  std::string model;
  std::string organise = "none";
  std::string prefix = "/sylva";
  double slop = 0.05;         // s
  double resolution = 0.2;    // m
  double length = 40.0;       // m
  int checkpoint = 50;        // input messages between two closes of the output bag
  RerunOptions rerun;
};

void runBag(const BagOptions& options, Context& ctx);

}  // namespace sylva::cli
