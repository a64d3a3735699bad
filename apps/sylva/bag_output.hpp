// Where `sylva bag` puts its results: a new bag (BagFileOutput) or a run folder (FolderOutput),
// behind one interface so the message loop (bag_session.cpp) does not care which.
//
// BagFileOutput(out, ...) writes OUT.partial, closed and indexed at every checkpoint, with
// OUT.progress.json = {"input", "settings", "done"} (input messages consumed); finish() renames
// the partial bag to OUT and removes the progress file. resume() reopens a partial bag in
// append mode and returns "done"; it throws sylva::Error naming the file when there is nothing to
// resume, the settings differ, or the partial bag was not closed (a hard kill between checkpoints).
// FolderOutput writes <id>_mask.png, <id>_score.tiff, <id>.label (each item all or nothing) and
// report.json through RunReport; resume() keeps the items the previous report lists as finished.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "command.hpp"
#include "output_folder.hpp"
#include "sylva/mapping/grid_map.hpp"
#include "sylva_ros/ros_messages.hpp"

namespace sylva::cli {

struct ImageResult {
  std::string id, topic;
  ros1::msg::Header header;
  double receiptS = 0.0;  // the input message's time in the bag
  cv::Mat mask, score;    // score may be empty
  nlohmann::json info;    // report fields
};

struct CloudResult {
  std::string id, topic;
  const ros1::msg::PointCloud2* input = nullptr;
  double receiptS = 0.0;
  std::vector<std::uint32_t> labels;
  const mapping::GridMap* map = nullptr;
  nlohmann::json info;
};

class BagRunOutput {
 public:
  virtual ~BagRunOutput() = default;
  // Returns how many input messages an earlier run already handled (0 = start afresh).
  virtual std::size_t resume() = 0;
  // True when the item was finished by the run being resumed (folder output only).
  virtual bool finished(const std::string& id) = 0;
  virtual void image(const ImageResult& r) = 0;
  virtual void cloud(const CloudResult& r) = 0;
  virtual void failed(const std::string& id, const std::string& error) = 0;
  // Called after every input message with the number consumed so far.
  virtual void consumed(std::size_t done) = 0;
  // The run ends: complete (publish the output) or interrupted (keep a resumable state).
  virtual void finish(bool complete, Context& ctx) = 0;
  virtual std::string where() const = 0;  // what to tell the user
};

struct BagOutputSettings {
  std::filesystem::path out;
  std::string input;
  std::string prefix;
  nlohmann::json settings;  // everything that changes the output; --resume requires the same
  nlohmann::json parameters;
  RerunOptions rerun;
  int checkpoint = 50;
};

std::unique_ptr<BagRunOutput> makeBagFileOutput(const BagOutputSettings& s);
std::unique_ptr<BagRunOutput> makeFolderOutput(const BagOutputSettings& s, std::size_t planned);

}  // namespace sylva::cli
