#include "sylva/io/file_set.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "point_cloud_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

void AtomicFileSet::add(fs::path path, std::string bytes) {
  for (const auto& f : files_)
    if (f.first == path) throw Error(path.string(), "listed twice in one output set");
  files_.emplace_back(std::move(path), std::move(bytes));
}

void AtomicFileSet::addJson(fs::path path, const nlohmann::json& json) { add(std::move(path), json.dump(2) + "\n"); }

void AtomicFileSet::addImage(fs::path path, const cv::Mat& image, const std::vector<int>& params) {
  if (image.empty()) throw Error(path.string(), "refusing to write an empty image");
  std::vector<uchar> buf;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string(), image, buf, params);
  } catch (const cv::Exception& e) {
    throw Error(path.string(), "cannot encode image: " + std::string(e.err));
  }
  if (!ok) throw Error(path.string(), "cannot encode image in this format");
  add(std::move(path), std::string(buf.begin(), buf.end()));
}

void AtomicFileSet::commit() {
  auto files = std::move(files_);
  files_.clear();
  // Stage 1: every temporary, written through writeFileAtomic so flushing and error text are shared.
  std::vector<fs::path> temporaries;
  const auto removeAll = [](const std::vector<fs::path>& paths) {
    std::error_code ec;
    for (const auto& p : paths) fs::remove(p, ec);
  };
  try {
    for (const auto& [path, bytes] : files) {
      const fs::path tmp = temporarySibling(path);
      writeFileAtomic(tmp, bytes);
      temporaries.push_back(tmp);
    }
  } catch (const Error& e) {
    removeAll(temporaries);
    // The temporary's name means nothing to the user: name the destination it was for.
    throw Error(files[temporaries.size()].first.string(), e.problem());
  }
  // Stage 2: the renames.
  std::vector<fs::path> placed;
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    fs::rename(temporaries[i], files[i].first, ec);
    if (ec) {
      removeAll(placed);
      removeAll({temporaries.begin() + static_cast<std::ptrdiff_t>(i), temporaries.end()});
      throw Error(files[i].first.string(), "cannot move temporary file into place: " + ec.message());
    }
    placed.push_back(files[i].first);
  }
}

std::string readFileBytes(const fs::path& path) { return detail::readFileBytes(path); }

nlohmann::json readJsonFile(const fs::path& path) {
  const std::string text = readFileBytes(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path.string(), std::string("not JSON: ") + e.what());
  }
}

}  // namespace sylva::io
