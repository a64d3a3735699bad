#include "cloud_support.hpp"

#include <malloc.h>

#include <chrono>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/io/file_set.hpp"

namespace sylva::cli {

namespace {
// The library names the parameter ("split"); the user typed --split.
io::CloudSplit parseSplitOption(const std::string& text) {
  try {
    return io::parseCloudSplit(text);
  } catch (const Error& e) {
    throw Error("--split", e.problem());
  }
}
}  // namespace

io::CloudSplit resolveSplit(const std::string& text, const io::CloudDataset& ds, bool training) {
  if (text != "auto") return parseSplitOption(text);
  if (ds.kind != "oakland") return io::CloudSplit::All;
  return training ? io::CloudSplit::Train : io::CloudSplit::Test;
}

void reuseFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

bool columnInSplit(int col, int cols, int sectors, io::CloudSplit split) {
  if (sectors <= 0 || split == io::CloudSplit::All) return true;
  const long long sector = static_cast<long long>(col) * sectors / cols;
  return (sector % 2 == 0) == (split == io::CloudSplit::Train);
}

io::CloudSplit resolveSectorSplit(const std::string& text, int sectors, bool training) {
  if (text != "auto") return parseSplitOption(text);
  if (sectors <= 0) return io::CloudSplit::All;
  return training ? io::CloudSplit::Train : io::CloudSplit::Test;
}

std::unique_ptr<terrain::CloudClassifier> loadCloudModel(const std::filesystem::path& path, const std::string& method) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path.string(), "model file not found");
  const nlohmann::json document = io::readJsonFile(path);
  const std::string found = terrain::cloudModelMethod(document, path.string());
  if (!method.empty() && found != method)
    throw Error(path.string(), "model was trained with --method " + found + ", not " + method);
  const std::filesystem::path folder = path.parent_path();
  return terrain::loadCloudClassifier(
      document, [&](const std::string& name) { return io::readFileBytes(folder / name); }, path.string());
}

void saveCloudModel(const terrain::CloudClassifier& classifier, const std::filesystem::path& path) {
  terrain::ModelFiles files = classifier.toModelFiles(path.filename().string());
  io::AtomicFileSet set;
  for (auto& [name, bytes] : files.companions) set.add(path.parent_path() / name, std::move(bytes));
  set.addJson(path, files.document);  // last: a reader that finds the document finds its companions
  set.commit();
}

cv::Mat cellClassImage(const io::RangeImage& ri, const std::vector<int>& classOfPoint) {
  cv::Mat out(ri.index.size(), CV_32S, cv::Scalar(-1));
  for (int r = 0; r < ri.index.rows; ++r) {
    const int* idx = ri.index.ptr<int>(r);
    int* o = out.ptr<int>(r);
    for (int c = 0; c < ri.index.cols; ++c)
      if (idx[c] >= 0) o[c] = classOfPoint[static_cast<std::size_t>(idx[c])];
  }
  return out;
}

terrain::CloudClassification classifyCloud(const terrain::CloudClassifier& model, const PointCloud& fileOrder,
                                           io::CloudLayout organise, cv::Mat* cellClass) {
  if (organise == io::CloudLayout::Unorganised) return model.classify(fileOrder);
  const auto t0 = std::chrono::steady_clock::now();
  const io::RangeImage ri = io::ousterRangeImage(fileOrder);
  const double organiseMs = sylva::millisecondsSince(t0);
  terrain::CloudClassification cells = model.classify(ri.organised);
  terrain::CloudClassification out;
  out.classNames = cells.classNames;
  out.classColors = cells.classColors;
  out.timings.record("organise", organiseMs);
  out.timings.append(cells.timings);
  out.classOfPoint.assign(fileOrder.size(), terrain::kUnclassified);
  const int cols = ri.index.cols;
  for (int r = 0; r < ri.index.rows; ++r) {
    const int* idx = ri.index.ptr<int>(r);
    for (int c = 0; c < cols; ++c)
      if (idx[c] >= 0)
        out.classOfPoint[static_cast<std::size_t>(idx[c])] =
            cells.classOfPoint[static_cast<std::size_t>(r) * cols + c];
  }
  if (cellClass) *cellClass = cellClassImage(ri, out.classOfPoint);
  return out;
}

cv::Mat renderClassStrip(const cv::Mat& cellClass, const std::vector<cv::Vec3b>& colors, int rowScale) {
  cv::Mat out(cellClass.rows * rowScale, cellClass.cols, CV_8UC3);
  for (int r = 0; r < cellClass.rows; ++r) {
    const int* cls = cellClass.ptr<int>(r);
    for (int s = 0; s < rowScale; ++s) {
      cv::Vec3b* o = out.ptr<cv::Vec3b>(r * rowScale + s);
      for (int c = 0; c < cellClass.cols; ++c) {
        const int k = cls[c];
        o[c] = k >= 0 && k < static_cast<int>(colors.size()) ? colors[static_cast<std::size_t>(k)]
               : k == -2                                      ? cv::Vec3b(128, 128, 128)
                                                              : cv::Vec3b(0, 0, 0);
      }
    }
  }
  return out;
}

}  // namespace sylva::cli
