#include "sylva/io/atomic_write.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sylva/core/error.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

namespace {

void ensureParent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw Error(path.string(), "cannot create folder " + parent.string() + ": " + ec.message());
}

void commit(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path.string(), "cannot move temporary file into place: " + ec.message());
  }
}

}  // namespace

fs::path temporarySibling(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + path.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(counter++) + path.extension().string();
  return path.parent_path() / name;
}

void writeFileAtomic(const fs::path& path, std::string_view bytes) {
  ensureParent(path);
  const fs::path tmp = temporarySibling(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(path.string(), std::string("cannot open for writing: ") + std::strerror(errno));
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(path.string(), std::string("write failed: ") + std::strerror(err));
  }
  commit(tmp, path);
}

void writeImageAtomic(const fs::path& path, const cv::Mat& image, const std::vector<int>& params) {
  if (image.empty()) throw Error(path.string(), "refusing to write an empty image");
  // Encoded in memory, then written as bytes: cv::imwrite does not report a write that fails
  // half-way (a full disk, a file-size limit) and would leave a truncated image to be renamed into
  // place; writeFileAtomic checks every byte and the fsync.
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string(), image, bytes, params);
  } catch (const cv::Exception& e) {
    throw Error(path.string(), "cannot encode image: " + std::string(e.err));
  }
  if (!ok) throw Error(path.string(), "cannot encode image in this format");
  writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void writeJsonAtomic(const fs::path& path, const nlohmann::json& json) {
  writeFileAtomic(path, json.dump(2) + "\n");
}

}  // namespace sylva::io
