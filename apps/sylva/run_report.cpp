#include "run_report.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "cli_util.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/version.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using nlohmann::json;

std::string utcTimestamp() {
  const std::time_t now = std::time(nullptr);
  char stamp[32] = {};
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return stamp;
}

json timingsJson(double totalMs, StageTimings stages) {
  stages.setTotalMs(totalMs);
  return stages.toJson();
}

RunReport::RunReport(std::string command, fs::path outDir)
    : command_(std::move(command)), outDir_(std::move(outDir)), start_(std::chrono::steady_clock::now()) {}

std::string RunReport::relative(const fs::path& path) const {
  const fs::path rel = path.lexically_normal().lexically_relative(outDir_.lexically_normal());
  if (rel.empty() || rel.native().rfind("..", 0) == 0) return path.string();
  return rel.string();
}

void RunReport::addItem(const std::string& id, json fields, const std::vector<std::pair<std::string, fs::path>>& outputs) {
  json item = {{"id", id}, {"error", nullptr}};
  json outs = json::object();
  for (const auto& [name, path] : outputs) {
    outs[name] = relative(path);
    outputs_.push_back(relative(path));
  }
  item["outputs"] = std::move(outs);
  item.update(fields);
  items_.push_back(std::move(item));
  ++written_;
}

void RunReport::addFailedItem(const std::string& id, const std::string& error, json fields) {
  json item = {{"id", id}, {"error", error}, {"outputs", json::object()}};
  item.update(fields);
  items_.push_back(std::move(item));
  ++failed_;
}

void RunReport::addResumedItem(json item) {
  item["resumed"] = true;
  if (item.contains("outputs") && item["outputs"].is_object())
    for (const auto& [name, path] : item["outputs"].items()) outputs_.push_back(path.get<std::string>());
  items_.push_back(std::move(item));
  ++written_;
}

void RunReport::addOutput(const fs::path& path) { outputs_.push_back(relative(path)); }

void RunReport::addFilesUnder(const fs::path& folder) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file()) addOutput(it->path());
}

void RunReport::addStage(const std::string& name, std::optional<double> ms) {
  if (ms)
    stages_.add(name, *ms);
  else
    stages_.declare(name);
}

void RunReport::addStages(const StageTimings& timings) {
  for (const StageTiming& s : timings.stages()) addStage(s.name, s.ms);
}

json RunReport::toJson() const {
  json j = {{"sylva_version", kVersion}, {"command", command_}, {"created_utc", utcTimestamp()}};
  j["parameters"] = parameters_;
  j["items"] = items_;
  j["summary"] = {{"items", planned_.value_or(written_ + failed_)}, {"written", written_}, {"failed", failed_}};
  j["timings"] = timingsJson(millisecondsSince(start_), stages_);
  j["interrupted"] = interrupted_;
  std::vector<std::string> outs = outputs_;
  std::sort(outs.begin(), outs.end());
  outs.erase(std::unique(outs.begin(), outs.end()), outs.end());
  j["outputs"] = outs;
  for (const auto& [key, value] : extra_.items())
    if (!j.contains(key)) j[key] = value;
  return j;
}

void RunReport::write(const std::string& name) {
  addOutput(outDir_ / name);
  io::writeJsonAtomic(outDir_ / name, toJson());
}

int batchExitCode(std::size_t written, std::size_t failed) {
  if (failed == 0) return 0;
  return written == 0 ? kExitFailure : kExitItemErrors;
}

void finishBatch(Context& ctx, const RunReport& report) {
  const int code = batchExitCode(report.written(), report.failed());
  if (code == kExitFailure) ctx.exitCode = kExitFailure;
  else if (code == kExitItemErrors && ctx.exitCode == 0) ctx.exitCode = kExitItemErrors;
}

nlohmann::json finiteStatistics(const cv::Mat& m) {
  double sum = 0, lo = INFINITY, hi = -INFINITY;
  std::size_t finite = 0;
  for (int y = 0; y < m.rows; ++y) {
    const float* p = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      if (!std::isfinite(p[x])) continue;
      ++finite;
      sum += p[x];
      lo = std::min(lo, static_cast<double>(p[x]));
      hi = std::max(hi, static_cast<double>(p[x]));
    }
  }
  const auto num = [&](double v) { return finite ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"finite_fraction", static_cast<double>(finite) / static_cast<double>(m.total())},
          {"min", num(lo)},
          {"max", num(hi)},
          {"mean", num(finite ? sum / static_cast<double>(finite) : 0.0)}};
}

}  // namespace sylva::cli
