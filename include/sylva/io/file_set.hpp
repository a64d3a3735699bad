// AtomicFileSet — several output files written as one unit (all or nothing), for products that
// only make sense together (a classified cloud's .label / .ply / .png, a model document and its
// companion files).
//
// Contract
// - add*() only collect: bytes are produced (images encoded, JSON dumped) when added, so an
//   encoding error throws before anything touches the disk. Paths must be distinct.
// - commit(): every file is written to a temporary sibling (io::temporarySibling), flushed and
//   fsync'ed; only when all temporaries exist are they renamed over their destinations, in the
//   order added. On any failure the temporaries are removed, files already renamed by this commit
//   are removed too, and sylva::Error names the file that failed: no file of the set is left under
//   its final name. (A destination that existed before and was already replaced is gone then: the
//   set guarantees "no partial new output", not a transaction over old files.) Parent folders are
//   created. commit() empties the set.
// - readFileBytes(path): the whole file; sylva::Error(path, "file not found" / ...) otherwise.
//   readJsonFile(path): the file parsed as JSON; sylva::Error(path, "not JSON: ...") otherwise.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include <nlohmann/json_fwd.hpp>

namespace sylva::io {

class AtomicFileSet {
 public:
  void add(std::filesystem::path path, std::string bytes);
  // Pretty-printed JSON (2-space indent) with a trailing newline, as writeJsonAtomic.
  void addJson(std::filesystem::path path, const nlohmann::json& json);
  // Encoded by OpenCV from the extension (as writeImageAtomic); throws sylva::Error(path, ...).
  void addImage(std::filesystem::path path, const cv::Mat& image, const std::vector<int>& params = {});

  std::size_t size() const noexcept { return files_.size(); }
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::string>> files_;
};

std::string readFileBytes(const std::filesystem::path& path);
nlohmann::json readJsonFile(const std::filesystem::path& path);

}  // namespace sylva::io
