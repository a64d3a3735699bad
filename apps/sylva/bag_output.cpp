#include "bag_output.hpp"

#include <rosbag/bag.h>

#include <system_error>

#include "product_writer.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva_ros/grid_map_message.hpp"
#include "sylva_ros/message_conversions.hpp"

namespace sylva::cli {

namespace {

namespace fs = std::filesystem;

::ros::Time bagReceiptTime(double s) { return std::max(::ros::Time(s), ::ros::TIME_MIN); }

class BagFileOutput final : public BagRunOutput {
 public:
  explicit BagFileOutput(BagOutputSettings s)
      : s_(std::move(s)), partial_(s_.out.string() + ".partial"), progress_(s_.out.string() + ".progress.json") {}
  // Left without finish() (an error escaped the message loop): close and record what the partial
  // bag holds, so --resume continues after the last message consumed. Never throws.
  ~BagFileOutput() override {
    try {
      if (bag_.isOpen()) closeWithProgress();
    } catch (...) {
    }
  }

  std::size_t resume() override {
    if (fs::exists(s_.out) && !s_.rerun.overwrite)
      throw Error(s_.out.string(), "already exists (give --overwrite to replace it)");
    if (!s_.rerun.resume) {
      if (fs::exists(partial_) && !s_.rerun.overwrite)
        throw Error(partial_.string(), "an interrupted run's partial bag is in the way (--resume continues it, --overwrite "
                                       "starts again)");
      std::error_code ec;
      fs::remove(progress_, ec);
      open(rosbag::bagmode::Write);
      return 0;
    }
    if (!fs::exists(progress_) || !fs::exists(partial_))
      throw Error(s_.out.string(), "nothing to resume (no " + partial_.filename().string() + " with " +
                                       progress_.filename().string() + " beside it)");
    const nlohmann::json p = io::readJsonFile(progress_);
    if (p.value("settings", nlohmann::json()) != s_.settings)
      throw Error(progress_.string(), "the interrupted run used other inputs or settings (" +
                                          p.value("settings", nlohmann::json()).dump() + "): rerun it with those, or --overwrite");
    try {
      open(rosbag::bagmode::Append);
    } catch (const Error& e) {
      throw Error(partial_.string(), std::string("cannot be continued (") + e.problem() +
                                         "; a run killed between two checkpoints leaves it unindexed): --overwrite starts again");
    }
    done_ = p.value("done", std::size_t{0});
    return done_;
  }
  bool finished(const std::string&) override { return false; }

  void image(const ImageResult& r) override {
    const ::ros::Time t = bagReceiptTime(r.receiptS);
    write(s_.prefix + "/vegetation/mask", t, ros1::maskMessage(r.mask, r.header));
    if (!r.score.empty()) write(s_.prefix + "/vegetation/score", t, ros1::scoreMessage(r.score, r.header));
  }
  void cloud(const CloudResult& r) override {
    const ::ros::Time t = bagReceiptTime(r.receiptS);
    write(s_.prefix + "/cloud", t, ros1::labelledCloudMessage(*r.input, r.labels));
    if (r.map) write(s_.prefix + "/grid_map", t, ros1::toGridMapMessage(*r.map, r.input->header.stamp));
  }
  void failed(const std::string&, const std::string&) override { ++failed_; }
  void consumed(std::size_t done) override {
    done_ = done;
    if (s_.checkpoint > 0 && done % static_cast<std::size_t>(s_.checkpoint) == 0) {
      closeWithProgress();
      open(rosbag::bagmode::Append);
    }
  }
  void finish(bool complete, Context& ctx) override {
    closeWithProgress();
    if (!complete) return;
    std::error_code ec;
    fs::rename(partial_, s_.out, ec);
    if (ec) throw Error(s_.out.string(), "cannot rename " + partial_.string() + ": " + ec.message());
    fs::remove(progress_, ec);
    if (failed_ > 0) ctx.exitCode = std::max(ctx.exitCode, failed_ == done_ ? kExitFailure : kExitItemErrors);
  }
  std::string where() const override { return s_.out.string(); }

 private:
  void open(rosbag::bagmode::BagMode mode) {
    try {
      bag_.open(partial_.string(), mode);
    } catch (const rosbag::BagException& e) {
      throw Error(partial_.string(), e.what());
    }
  }
  template <class M>
  void write(const std::string& topic, ::ros::Time t, const M& m) {
    try {
      bag_.write(topic, t, m);
    } catch (const rosbag::BagException& e) {
      throw Error(partial_.string(), e.what());
    }
  }
  void closeWithProgress() {
    if (bag_.isOpen()) bag_.close();
    io::writeFileAtomic(progress_, nlohmann::json{{"input", s_.input}, {"settings", s_.settings}, {"done", done_}}.dump(2) + "\n");
  }

  BagOutputSettings s_;
  fs::path partial_, progress_;
  rosbag::Bag bag_;
  std::size_t done_ = 0, failed_ = 0;
};

class FolderOutput final : public BagRunOutput {
 public:
  FolderOutput(BagOutputSettings s, std::size_t planned) : s_(std::move(s)), report_("bag", s_.out), planned_(planned) {}

  std::size_t resume() override {
    finished_ = prepareOutputFolder(s_.out, s_.rerun, "bag").finishedItems(s_.out);
    report_.parameters() = s_.parameters;
    report_.setPlanned(planned_);
    return 0;
  }
  bool finished(const std::string& id) override {
    const auto it = finished_.find(id);
    if (it == finished_.end()) return false;
    report_.addResumedItem(it->second);
    return true;
  }
  void image(const ImageResult& r) override {
    std::vector<Product> products;
    std::vector<std::pair<std::string, fs::path>> files;
    products.push_back(imageProduct(s_.out / (r.id + "_mask.png"), r.mask));
    files.emplace_back("mask", products.back().path);
    if (!r.score.empty()) {
      products.push_back(imageProduct(s_.out / (r.id + "_score.tiff"), r.score));
      files.emplace_back("score", products.back().path);
    }
    writeAllOrNothing(products);
    report_.addItem(r.id, r.info, files);
  }
  void cloud(const CloudResult& r) override {
    const fs::path labels = s_.out / (r.id + ".label");
    io::writeLabelFile(labels, r.labels);
    report_.addItem(r.id, r.info, {{"labels", labels}});
  }
  void failed(const std::string& id, const std::string& error) override { report_.addFailedItem(id, error); }
  void consumed(std::size_t) override {}
  void finish(bool complete, Context& ctx) override {
    if (!complete) report_.markInterrupted();
    report_.write();
    finishBatch(ctx, report_);
  }
  std::string where() const override { return (s_.out / "report.json").string(); }

 private:
  BagOutputSettings s_;
  RunReport report_;
  std::size_t planned_;
  std::map<std::string, nlohmann::json> finished_;
};

}  // namespace

std::unique_ptr<BagRunOutput> makeBagFileOutput(const BagOutputSettings& s) { return std::make_unique<BagFileOutput>(s); }
std::unique_ptr<BagRunOutput> makeFolderOutput(const BagOutputSettings& s, std::size_t planned) {
  return std::make_unique<FolderOutput>(s, planned);
}

}  // namespace sylva::cli
